// Text helpers shared by the io readers and writers. Internal to the io layer: other layers use
// the public headers (sequence.h, trajectory_io.h, image.h).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace matchloc::io {

// `text` without the spaces, tabs and carriage returns around it.
std::string_view trim(std::string_view text);

// ASCII lower case, for names matched case-insensitively (CSV columns, file extensions).
std::string lower(std::string text);

// The trimmed fields between `separator`s: n separators give n + 1 fields, empty ones included.
std::vector<std::string_view> split(std::string_view text, char separator);

// The runs of characters between spaces, tabs and carriage returns.
std::vector<std::string_view> split_whitespace(std::string_view text);

// The finite double that fills all of `token` (an optional sign, '+' included, and no spaces),
// read the same whatever the locale. Otherwise throws InputError(where, prefix + "'token' is not
// a number" / "is out of the range of a double" / "is not a finite number"); `prefix` says which
// value it is, e.g. "line 3: " or "timestamp ".
double parse_number(std::string_view token, const std::string& where, const std::string& prefix);

// The shortest decimal form that reads back to the same double, whatever the locale.
std::string format_number(double value);

// "file:line", the `where` of errors about one line of a file.
std::string at_line(const std::string& file, std::size_t line);

struct TextLine {
  std::size_t number;  // 1-based line number in the file, for messages
  std::string text;    // trimmed
};

// The lines of a text file that hold data: blank lines and lines starting with '#' (after
// blanks) are left out, and a UTF-8 byte-order mark is dropped. Throws InputError when the file
// cannot be opened; an empty result is the caller's to judge.
std::vector<TextLine> read_content_lines(const std::string& path);

// A CSV file whose first content line names the columns, matched case-insensitively.
struct Csv {
  std::string file;
  std::vector<std::string> columns;
  std::vector<TextLine> rows;                    // the lines after the header
  std::vector<std::vector<std::string>> fields;  // per row, one per column, trimmed

  std::optional<std::size_t> column(const std::string& name) const;
  // Throws InputError naming the file when the header has no such column.
  std::size_t require_column(const std::string& name) const;
};

// Throws InputError for a missing or empty file and for a row whose field count differs from
// the header's (naming file:line).
Csv read_csv(const std::string& file);

}  // namespace matchloc::io
