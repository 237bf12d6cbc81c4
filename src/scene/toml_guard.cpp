#include "scene/toml_guard.h"

#include <cstdint>

#include <fmt/format.h>

#include "fss/error.h"

namespace fss::detail {
namespace {

// Length of the UTF-8 sequence at text[i] (1..4), or 0 when it is not well-formed UTF-8
// (stray continuation bytes, overlong forms, surrogates, beyond U+10FFFF, cut short).
std::size_t utf8_length(std::string_view text, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<std::uint8_t>(text[k]); };
  const std::uint8_t c = b(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  std::uint8_t lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) n = 2;
  else if (c == 0xE0) n = 3, lo = 0xA0;
  else if (c == 0xED) n = 3, hi = 0x9F;  // no UTF-16 surrogates
  else if (c >= 0xE1 && c <= 0xEF) n = 3;
  else if (c == 0xF0) n = 4, lo = 0x90;
  else if (c >= 0xF1 && c <= 0xF3) n = 4;
  else if (c == 0xF4) n = 4, hi = 0x8F;
  else return 0;
  if (i + n > text.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

enum class State { normal, comment, basic, literal, ml_basic, ml_literal };

}  // namespace

void check_toml_text(std::string_view text, std::string_view name) {
  std::size_t line = 1, line_start = 0;
  auto fail = [&](std::size_t i, const char* what) {
    throw InputError(fmt::format("{}:{}:{}: {}", name, line, i - line_start + 1, what));
  };
  auto starts = [&](std::size_t i, std::string_view s) { return text.substr(i, s.size()) == s; };
  // Past a multi-line string's closing quotes: up to two quotes may precede the delimiter
  // ("""a""""" ends after all five), and they are content.
  auto past_quotes = [&](std::size_t i) {
    const char q = text[i];
    while (i < text.size() && text[i] == q) ++i;
    return i;
  };
  State state = State::normal;
  bool after_line_ending_backslash = false;  // in a multi-line basic string, before the next text
  std::size_t i = starts(0, "\xEF\xBB\xBF") ? 3 : 0;  // a byte-order mark, which toml++ skips
  while (i < text.size()) {
    const char c = text[i];
    if (static_cast<std::uint8_t>(c) >= 0x80) {
      const std::size_t n = utf8_length(text, i);
      if (n == 0) fail(i, "not UTF-8 text; a TOML scene file is UTF-8");
      const bool in_text = state != State::normal && !after_line_ending_backslash;
      if (!in_text)
        fail(i, after_line_ending_backslash
                    ? "a non-ASCII character right after a line-ending backslash; put an ASCII "
                      "character or an escape such as \\u00a7 first"
                    : "a non-ASCII character outside a string or comment; TOML allows them only "
                      "in strings and comments");
      i += n;
      continue;
    }
    if (c == '\n') {
      ++line;
      line_start = i + 1;
      // A newline ends a comment, and (as an error toml++ reports) a one-line string.
      if (state == State::comment || state == State::basic || state == State::literal) state = State::normal;
      ++i;
      continue;
    }
    if (after_line_ending_backslash && c != ' ' && c != '\t' && c != '\r') after_line_ending_backslash = false;
    switch (state) {
      case State::normal:
        if (c == '#') state = State::comment;
        else if (starts(i, "\"\"\"")) state = State::ml_basic, i += 2;
        else if (starts(i, "'''")) state = State::ml_literal, i += 2;
        else if (c == '"') state = State::basic;
        else if (c == '\'') state = State::literal;
        break;
      case State::comment:
        break;
      case State::basic:
        // Skips the escaped character when it is ASCII; anything else toml++ refuses itself.
        if (c == '\\' && i + 1 < text.size() && text[i + 1] != '\n' &&
            static_cast<std::uint8_t>(text[i + 1]) < 0x80)
          ++i;
        else if (c == '"') state = State::normal;
        break;
      case State::literal:
        if (c == '\'') state = State::normal;
        break;
      case State::ml_basic:
        if (c == '\\') {
          std::size_t k = i + 1;
          while (k < text.size() && (text[k] == ' ' || text[k] == '\t' || text[k] == '\r')) ++k;
          if (k < text.size() && text[k] == '\n') {
            after_line_ending_backslash = true;  // whitespace and newlines up to the next text
            i = k;
            continue;
          }
          if (k == i + 1 && i + 1 < text.size() && static_cast<std::uint8_t>(text[i + 1]) < 0x80) ++i;
        } else if (starts(i, "\"\"\"")) {
          state = State::normal;
          i = past_quotes(i);
          continue;
        }
        break;
      case State::ml_literal:
        if (starts(i, "'''")) {
          state = State::normal;
          i = past_quotes(i);
          continue;
        }
        break;
    }
    ++i;
  }
}

}  // namespace fss::detail
