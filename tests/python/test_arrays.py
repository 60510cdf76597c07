"""The time series arrays are views of one C++ buffer owned by a capsule: no copy is made, and the
memory lives as long as any array of it."""
import gc

import numpy as np

import ddmr


def test_arrays_are_zero_copy_views_of_one_owner():
    ts = ddmr.simulate(ddmr.preset("p3dx")).timeseries
    owners = {id(a.base) for a in ts.values()}
    assert len(owners) == 1  # one owner for every column
    for name, a in ts.items():
        assert a.base is not None, name
        assert not a.flags.owndata, name
        assert type(a.base).__name__ == "PyCapsule", name
        assert a.flags.c_contiguous and a.dtype == np.float64, name


def test_an_array_outlives_its_result_and_dict():
    r = ddmr.simulate(ddmr.preset("p3dx"))
    energy = r.timeseries["energy_J"]
    before = energy.copy()
    del r
    gc.collect()
    junk = [np.ones(1000) for _ in range(100)]  # reuse of freed memory would show up below
    assert np.array_equal(energy, before)
    assert energy.base is not None and not energy.flags.owndata
    del junk


def test_columns_are_the_csv_columns():
    s = ddmr.preset("p3dx")
    ts = ddmr.simulate(s).timeseries
    assert list(ts)[:3] == ["time_s", "x_m", "y_m"]
    assert "soc" not in ts  # battery columns only with a [battery]
    # rows on the output clock: t = 0, 0.001, ..., 10 s (10001 rows)
    assert ts["time_s"].shape == (10001,)
    assert ts["time_s"][0] == 0.0 and ts["time_s"][-1] == 10.0
