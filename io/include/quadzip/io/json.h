// JSON for tools: a small object writer (keys in the order added, strings escaped: file names
// may hold quotes, backslashes or control bytes; numbers in a fixed format), and the one JSON
// description of a stream, which `quadzip info --json`, the Python module and the WebAssembly
// decoder all give.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "quadzip/quadzip.h"

namespace quadzip::io {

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

// The facts of a stream (from inspect()) as a JSON object, with `quadzip info --json`'s keys in
// its order; "file" first if `file` is given.
std::string stream_info_json(const StreamInfo& info, std::optional<std::string_view> file = std::nullopt);

}  // namespace quadzip::io
