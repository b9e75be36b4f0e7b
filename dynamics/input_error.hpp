#pragma once
/// @file input_error.hpp
/// The exception for bad user input (model files, motion files, problem files): it always carries
/// where the problem is (file, line, column — 1-based, 0 when unknown) and what was expected.

#include <stdexcept>
#include <string>

namespace predyn {

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, int column, const std::string& what_expected)
      : std::runtime_error(format(file, line, column, what_expected)),
        file_(std::move(file)),
        line_(line),
        column_(column) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }

 private:
  static std::string format(const std::string& file, int line, int column, const std::string& msg) {
    std::string s;
    s.reserve(file.size() + msg.size() + 24);
    s.append(file);
    if (line > 0) s.append(":").append(std::to_string(line));
    if (column > 0) s.append(":").append(std::to_string(column));
    s.append(": ").append(msg);
    return s;
  }
  std::string file_;
  int line_, column_;
};

}  // namespace predyn
