// Private to src/dynamics: typed access to the fields of a JSON instance file, every failure a
// coevo::parse_error "<file>: field '<key>': <problem>".
#pragma once
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/core/types.hpp"

namespace coevo::dynamics::detail {

class JsonFields {
 public:
  using json = nlohmann::json;

  explicit JsonFields(std::string path) : m_path(std::move(path)) {
    std::ifstream in(m_path);
    if (!in) throw parse_error(m_path + ": cannot open file for reading");
    m_doc = parse(in, m_path);
    if (!m_doc.is_object()) throw parse_error(m_path + ": top level must be a JSON object");
  }

  /// Parses JSON text (a string or a stream); every nlohmann error (syntax, but also
  /// out_of_range such as a number overflowing a double) becomes a coevo::parse_error, and so does
  /// a key given twice in one object (RFC 8259 leaves its meaning open; nlohmann keeps the last).
  template <typename Input>
  [[nodiscard]] static json parse(Input&& in, const std::string& source) {
    std::vector<std::vector<std::string>> keys;  // the keys seen in each open object
    auto no_duplicate_keys = [&](int, json::parse_event_t event, json& parsed) {
      if (event == json::parse_event_t::object_start) keys.emplace_back();
      if (event == json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
      if (event == json::parse_event_t::key && !keys.empty()) {
        const std::string key = parsed.get<std::string>();
        for (const auto& k : keys.back())
          if (k == key)
            throw parse_error(source + ": the key '" + key + "' is given twice in one object (give each key once)");
        keys.back().push_back(key);
      }
      return true;
    };
    try {
      return json::parse(std::forward<Input>(in), no_duplicate_keys);
    } catch (const json::exception& e) {
      throw parse_error(source + ": not valid JSON: " + e.what());
    }
  }
  JsonFields(std::string path, json doc) : m_path(std::move(path)), m_doc(std::move(doc)) {
    if (!m_doc.is_object()) throw parse_error(m_path + ": top level must be a JSON object");
  }

  [[nodiscard]] const std::string& path() const { return m_path; }
  [[nodiscard]] const json& doc() const { return m_doc; }
  [[nodiscard]] bool has(const std::string& key) const { return m_doc.contains(key); }

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw parse_error(m_path + ": field '" + key + "': " + problem);
  }

  [[nodiscard]] const json& get(const std::string& key) const {
    if (!m_doc.contains(key)) fail(key, "missing");
    return m_doc.at(key);
  }

  [[nodiscard]] double number(const std::string& key) const {
    const json& v = get(key);
    if (!v.is_number()) fail(key, "expected a number, got " + std::string(v.type_name()));
    return v.get<double>();
  }
  [[nodiscard]] Index nonnegative_int(const std::string& key) const {
    const json& v = get(key);
    if (!v.is_number_integer() || v.get<long long>() < 0)
      fail(key, "expected a non-negative integer, got " + v.dump());
    return static_cast<Index>(v.get<long long>());
  }
  [[nodiscard]] Index positive_int(const std::string& key) const {
    const json& v = get(key);
    if (!v.is_number_integer() || v.get<long long>() <= 0)
      fail(key, "expected a positive integer, got " + v.dump());
    return static_cast<Index>(v.get<long long>());
  }
  [[nodiscard]] std::string string(const std::string& key) const {
    const json& v = get(key);
    if (!v.is_string()) fail(key, "expected a string, got " + std::string(v.type_name()));
    return v.get<std::string>();
  }
  [[nodiscard]] std::vector<std::string> strings(const std::string& key, Index n) const {
    const json& v = get(key);
    if (!v.is_array()) fail(key, "expected a list of strings, got " + std::string(v.type_name()));
    if (static_cast<Index>(v.size()) != n)
      fail(key, "has " + std::to_string(v.size()) + " entries, expected " + std::to_string(n));
    std::vector<std::string> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string()) fail(key, "entry " + std::to_string(i) + " is not a string");
      out.push_back(v[i].get<std::string>());
    }
    return out;
  }

  [[nodiscard]] static double entry(const JsonFields& f, const std::string& key, const json& e,
                                    const std::string& where) {
    if (!e.is_number()) f.fail(key, where + " is not a number (" + e.dump() + ")");
    const double x = e.get<double>();
    if (!std::isfinite(x)) f.fail(key, where + " is not finite");
    return x;
  }

  [[nodiscard]] Vec vector(const std::string& key, Index n) const {
    const json& v = get(key);
    if (!v.is_array()) fail(key, "expected a list of numbers, got " + std::string(v.type_name()));
    if (static_cast<Index>(v.size()) != n)
      fail(key, "has " + std::to_string(v.size()) + " entries, expected " + std::to_string(n));
    Vec out(n);
    for (Index i = 0; i < n; ++i)
      out(i) = entry(*this, key, v[static_cast<std::size_t>(i)], "entry " + std::to_string(i));
    return out;
  }

  /// Row-major list of rows.
  [[nodiscard]] Mat matrix(const std::string& key, Index rows, Index cols) const {
    const json& v = get(key);
    if (!v.is_array()) fail(key, "expected a list of rows, got " + std::string(v.type_name()));
    if (static_cast<Index>(v.size()) != rows)
      fail(key, "has " + std::to_string(v.size()) + " rows, expected " + std::to_string(rows));
    Mat out(rows, cols);
    for (Index i = 0; i < rows; ++i) {
      const json& row = v[static_cast<std::size_t>(i)];
      if (!row.is_array()) fail(key, "row " + std::to_string(i) + " is not a list");
      if (static_cast<Index>(row.size()) != cols)
        fail(key, "row " + std::to_string(i) + " has " + std::to_string(row.size()) +
                      " entries, expected " + std::to_string(cols));
      for (Index j = 0; j < cols; ++j)
        out(i, j) = entry(*this, key, row[static_cast<std::size_t>(j)],
                          "entry (" + std::to_string(i) + ", " + std::to_string(j) + ")");
    }
    return out;
  }

  /// List of [i, j] pairs with 0 <= i, j < n, i != j.
  [[nodiscard]] std::vector<std::pair<Index, Index>> edges(const std::string& key, Index n) const {
    const json& v = get(key);
    if (!v.is_array()) fail(key, "expected a list of [i, j] pairs, got " + std::string(v.type_name()));
    std::vector<std::pair<Index, Index>> out;
    out.reserve(v.size());
    for (std::size_t e = 0; e < v.size(); ++e) {
      const json& p = v[e];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number_integer() || !p[1].is_number_integer())
        fail(key, "entry " + std::to_string(e) + " must be a pair of integers, got " + p.dump());
      const auto i = p[0].get<long long>(), j = p[1].get<long long>();
      if (i < 0 || j < 0 || i >= n || j >= n)
        fail(key, "entry " + std::to_string(e) + " = " + p.dump() + " has a node outside [0, " +
                      std::to_string(n) + ")");
      if (i == j) fail(key, "entry " + std::to_string(e) + " = " + p.dump() + " is a self-loop");
      out.emplace_back(static_cast<Index>(i), static_cast<Index>(j));
    }
    return out;
  }

 private:
  std::string m_path;
  json m_doc;
};

}  // namespace coevo::dynamics::detail
