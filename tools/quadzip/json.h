// A small JSON object writer for `info --json`: keys in the order added, strings escaped
// (file names may hold quotes, backslashes or control bytes), numbers in a fixed format.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>

namespace quadzip::cli {

class JsonObject {
 public:
  JsonObject& add(std::string_view key, std::string_view value);
  JsonObject& add(std::string_view key, const char* value) { return add(key, std::string_view(value)); }
  JsonObject& add(std::string_view key, bool value) { return raw(key, value ? "true" : "false"); }
  template <class T>
    requires(std::is_integral_v<T> && !std::is_same_v<T, bool>)
  JsonObject& add(std::string_view key, T value) {
    return raw(key, std::to_string(value));
  }
  // decimals < 0: the shortest form that reads back to the same double.
  JsonObject& add(std::string_view key, double value, int decimals = -1);
  JsonObject& add(std::string_view key, const JsonObject& nested) { return raw(key, nested.str()); }
  // A value that is already JSON (an array, say).
  JsonObject& raw(std::string_view key, std::string_view json);
  std::string str() const { return "{" + body_ + "}"; }

 private:
  std::string body_;
};

std::string json_string(std::string_view s);  // quoted and escaped
std::string json_number(double value, int decimals = -1);  // NaN and infinities as null

}  // namespace quadzip::cli
