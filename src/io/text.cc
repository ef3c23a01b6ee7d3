#include "io/text.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>

#include "core/error.h"

namespace matchloc::io {
namespace {

constexpr std::string_view kBlanks = " \t\r";

}  // namespace

std::string_view trim(std::string_view text) {
  const std::size_t first = text.find_first_not_of(kBlanks);
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(kBlanks) - first + 1);
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::vector<std::string_view> split(std::string_view text, char separator) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find(separator, start)) != std::string_view::npos;
       start = end + 1) {
    fields.push_back(trim(text.substr(start, end - start)));
  }
  fields.push_back(trim(text.substr(start)));
  return fields;
}

std::vector<std::string_view> split_whitespace(std::string_view text) {
  std::vector<std::string_view> tokens;
  std::size_t start = 0;
  while ((start = text.find_first_not_of(kBlanks, start)) != std::string_view::npos) {
    const std::size_t end = std::min(text.find_first_of(kBlanks, start), text.size());
    tokens.push_back(text.substr(start, end - start));
    start = end;
  }
  return tokens;
}

double parse_number(std::string_view token, const std::string& where, const std::string& prefix) {
  const auto problem = [&](const char* what) {
    return InputError(where, prefix + "'" + std::string(token) + "' " + what);
  };
  // from_chars is locale-independent but rejects the '+' that some writers put first.
  const std::string_view digits = (!token.empty() && token[0] == '+') ? token.substr(1) : token;
  if (digits.empty() || (digits.size() < token.size() && digits[0] == '-')) {
    throw problem("is not a number");
  }
  double value = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (error == std::errc::result_out_of_range) throw problem("is out of the range of a double");
  if (error != std::errc() || end != digits.data() + digits.size()) {
    throw problem("is not a number");
  }
  if (!std::isfinite(value)) throw problem("is not a finite number");
  return value;
}

std::string format_number(double value) {
  std::array<char, 32> text{};  // the longest shortest form, -2.2250738585072014e-308, has 24
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  return std::string(text.data(), result.ptr);
}

std::string at_line(const std::string& file, std::size_t line) {
  return file + ":" + std::to_string(line);
}

std::vector<TextLine> read_content_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the file");
  std::vector<TextLine> lines;
  std::string text;
  for (std::size_t number = 1; std::getline(in, text); ++number) {
    if (number == 1 && text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // UTF-8 BOM
    const std::string_view content = trim(text);
    if (!content.empty() && content.front() != '#') lines.push_back({number, std::string(content)});
  }
  return lines;
}

std::optional<std::size_t> Csv::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (lower(columns[i]) == lower(name)) return i;
  }
  return std::nullopt;
}

std::size_t Csv::require_column(const std::string& name) const {
  if (auto index = column(name)) return *index;
  throw InputError(file, "the header has no '" + name + "' column");
}

Csv read_csv(const std::string& file) {
  Csv csv{file, {}, read_content_lines(file), {}};
  if (csv.rows.empty()) throw InputError(file, "empty file (expected a header line)");
  const std::vector<std::string_view> header = split(csv.rows.front().text, ',');
  csv.columns.assign(header.begin(), header.end());
  csv.rows.erase(csv.rows.begin());
  for (const TextLine& row : csv.rows) {
    const std::vector<std::string_view> fields = split(row.text, ',');
    if (fields.size() != csv.columns.size()) {
      throw InputError(at_line(file, row.number), "expected " + std::to_string(csv.columns.size()) +
                                                      " fields, found " +
                                                      std::to_string(fields.size()));
    }
    csv.fields.emplace_back(fields.begin(), fields.end());
  }
  return csv;
}

}  // namespace matchloc::io
