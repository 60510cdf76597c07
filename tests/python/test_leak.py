"""No leak over 10^5 calls: the resident memory (/proc/self/statm) stays flat after a warm-up.

Bound: 2 MiB. A leak of 24 bytes a call (one small allocation) would add 2.4 MB over 10^5 calls,
so anything that leaks per call fails; the bound leaves room for the allocator and Python's
free lists settling (a few hundred kB measured)."""
import os

import ddmr

PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE


def test_resident_memory_stays_flat_over_1e5_calls():
    s = ddmr.preset("p3dx")
    s2 = ddmr.preset("p3dx")
    s2["motor.inductance"] = 6.6e-4

    def calls(n):
        for i in range(n):
            r = ddmr.simulate(s if i % 2 else s2, timeseries=False)
            assert r.ok
            if i % 100 == 0:  # the summary dict, the time series and a key set now and then
                _ = r.summary["energy"]["net_J"]
                s["payload.mass"] = float(i % 7)
            if i % 1000 == 0:
                _ = ddmr.simulate(s).timeseries["power_W"][-1]
                try:
                    s["motor.resistance"] = -1.0
                except ddmr.InputError:
                    pass

    calls(10_000)  # warm-up: caches, free lists, the allocator's arenas
    before = rss_bytes()
    calls(100_000)
    growth = rss_bytes() - before
    assert growth < 2 * 1024 * 1024, f"resident memory grew by {growth} bytes"
