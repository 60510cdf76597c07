// Output rows as columns owned by one C++ object, handed to numpy without a copy.
#pragma once

#include <string_view>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace ddmr::python {

/// Named columns of doubles; to_dict() moves them into a capsule that owns them, and every array
/// of the dict is a view of its column (arr.base is the capsule, arr.flags.owndata is False).
struct ColumnStore {
  std::vector<std::string_view> names;  ///< the CSV header names (static strings of the registry)
  std::vector<std::vector<double>> columns;

  void reserve(std::size_t rows) {
    for (auto& c : columns) c.reserve(rows);
  }
  void add_column(std::string_view name) {
    names.push_back(name);
    columns.emplace_back();
  }
};

/// {name: numpy array} of the store's columns, in column order; the store is moved into the
/// capsule that owns the arrays' memory.
inline pybind11::dict to_dict(ColumnStore&& store) {
  namespace py = pybind11;
  auto* owner = new ColumnStore(std::move(store));
  py::capsule capsule(owner, [](void* p) { delete static_cast<ColumnStore*>(p); });
  py::dict d;
  for (std::size_t i = 0; i < owner->names.size(); ++i) {
    std::vector<double>& c = owner->columns[i];
    d[py::str(owner->names[i].data(), owner->names[i].size())] =
        py::array_t<double>({static_cast<py::ssize_t>(c.size())}, {py::ssize_t{sizeof(double)}},
                            c.data(), capsule);
  }
  return d;
}

}  // namespace ddmr::python
