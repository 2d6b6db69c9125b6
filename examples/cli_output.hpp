// Output layer shared by the command-line tools (examples/*.cpp) and the fuzz targets that
// serialise what a tool would print (tests/fuzz/fuzz_*.cpp): messages may quote bytes of the
// user's input (an SDPA token, a gnep-anchor/1 expression or id, a file name), which need not be
// valid UTF-8. Every string a tool prints or puts into JSON goes through escape_bytes, so the
// JSON is always valid and the terminal never receives raw control or invalid bytes.
//
//   std::cout << coevo::cli::dump(j) << "\n";              // never throws json type_error 316
//   std::cerr << coevo::cli::escape_bytes(e.what()) << "\n";
#pragma once
#include <cstddef>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace coevo::cli {

/// Length (2..4) of the well-formed UTF-8 sequence of a non-ASCII lead byte at s[i], or 0 when
/// the bytes there are not one (RFC 3629 Table 3-7: no overlong forms, no surrogates, at most
/// U+10FFFF, no truncated sequence).
inline std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  std::size_t len = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
  } else if (c == 0xE0) {
    len = 3, lo = 0xA0;
  } else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) {
    len = 3;
  } else if (c == 0xED) {
    len = 3, hi = 0x9F;
  } else if (c == 0xF0) {
    len = 4, lo = 0x90;
  } else if (c >= 0xF1 && c <= 0xF3) {
    len = 4;
  } else if (c == 0xF4) {
    len = 4, hi = 0x8F;
  } else {
    return 0;
  }
  if (i + len > s.size() || byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < len; ++k)
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  return len;
}

/// s with every byte that is not part of well-formed UTF-8, and every ASCII control character
/// other than newline and tab (and DEL), written as \xNN (two lower-case hex digits). Valid UTF-8
/// text without control characters is returned unchanged.
inline std::string escape_bytes(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  const auto hex = [&](unsigned char c) {
    char buf[5];
    std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(c));
    out += buf;
  };
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F) hex(c);
      else out += static_cast<char>(c);
      ++i;
      continue;
    }
    const std::size_t len = utf8_sequence_length(s, i);
    if (len == 0) {
      hex(c);
      ++i;
    } else {
      out.append(s.substr(i, len));
      i += len;
    }
  }
  return out;
}

/// A copy of j with escape_bytes applied to every string value and every object key.
inline nlohmann::json escaped(const nlohmann::json& j) {
  if (j.is_string()) return escape_bytes(j.get_ref<const std::string&>());
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : j) out.push_back(escaped(v));
    return out;
  }
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, v] : j.items()) out[escape_bytes(k)] = escaped(v);
    return out;
  }
  return j;
}

/// The JSON text of escaped(j) (indent as nlohmann::json::dump): valid UTF-8 JSON whatever bytes
/// j's strings hold. Strict error handling, so a string escape_bytes missed is a finding of the
/// fuzz targets, not silently replaced.
inline std::string dump(const nlohmann::json& j, int indent = -1) { return escaped(j).dump(indent); }

}  // namespace coevo::cli
