#pragma once
// Packing plain values into a byte string and back (opaque checkpoint sidecar states). Host byte
// order (little-endian on every supported machine); reading past the end throws InputError.
#include "dempnm/core/error.hpp"

#include <cstdint>
#include <cstring>
#include <string>

namespace dempnm {

template <class T> void put_bytes(std::string& out, const T& v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out.append(b, sizeof(T));
}

inline void put_string(std::string& out, const std::string& s) {
    put_bytes(out, static_cast<std::uint64_t>(s.size()));
    out += s;
}

/// Reads a T at `at` and advances it; `what` names the state in the error.
template <class T> T get_bytes(const std::string& in, std::size_t& at, const char* what) {
    if (at + sizeof(T) > in.size())
        throw InputError(std::string(what) + ": truncated (" + std::to_string(in.size()) +
                         " bytes)");
    T v;
    std::memcpy(&v, in.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
}

inline std::string get_string(const std::string& in, std::size_t& at, const char* what) {
    const auto n = get_bytes<std::uint64_t>(in, at, what);
    if (at + n > in.size())
        throw InputError(std::string(what) + ": truncated string");
    std::string s = in.substr(at, n);
    at += n;
    return s;
}

} // namespace dempnm
