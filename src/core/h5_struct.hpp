// SPDX-License-Identifier: MIT
/// @file One HDF5 mapping per struct: a table of (attribute name, member) pairs that both writes
/// a struct's scalars as attributes of one object and reads them back, so that the two directions
/// cannot drift apart. Integers are stored as int64 (unsigned counters too; bool as 0/1), reals as
/// double, strings as UTF-8 (an empty string is not written). A field marked optional may be
/// missing on reading (files written before it existed): the member keeps its default.
#pragma once
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "core/h5.hpp"

namespace granshock::h5 {

template <class S>
struct Field {
  using Member = std::variant<std::uint64_t S::*, std::int64_t S::*, int S::*, double S::*,
                              bool S::*, std::string S::*>;
  const char* name;
  Member member;
  bool optional = false;
};

template <class S>
void write_fields(File& f, const std::string& obj, const S& s, const std::vector<Field<S>>& map) {
  for (const Field<S>& fd : map)
    std::visit(
        [&](auto m) {
          using T = std::remove_cvref_t<decltype(s.*m)>;
          if constexpr (std::is_same_v<T, double>)
            f.attr(obj, fd.name, s.*m);
          else if constexpr (std::is_same_v<T, std::string>) {
            if (!(s.*m).empty()) f.attr(obj, fd.name, s.*m);
          } else if constexpr (std::is_same_v<T, bool>)
            f.attr(obj, fd.name, static_cast<std::int64_t>(s.*m ? 1 : 0));
          else
            f.attr(obj, fd.name, static_cast<std::int64_t>(s.*m));
        },
        fd.member);
}

template <class S>
void read_fields(const File& f, const std::string& obj, S& s, const std::vector<Field<S>>& map) {
  for (const Field<S>& fd : map) {
    if (fd.optional && !f.has_attr(obj, fd.name)) continue;
    std::visit(
        [&](auto m) {
          using T = std::remove_cvref_t<decltype(s.*m)>;
          if constexpr (std::is_same_v<T, double>)
            s.*m = f.read_attr_double(obj, fd.name);
          else if constexpr (std::is_same_v<T, std::string>)
            s.*m = f.read_attr_string(obj, fd.name);
          else if constexpr (std::is_same_v<T, bool>)
            s.*m = f.read_attr_int64(obj, fd.name) != 0;
          else
            s.*m = static_cast<T>(f.read_attr_int64(obj, fd.name));
        },
        fd.member);
  }
}

}  // namespace granshock::h5
