// Errors in user input (files, options), carrying where the problem is. Host code may
// use exceptions; each verb catches these at its boundary, prints what() and exits 1.
#pragma once

#include <stdexcept>
#include <string>

namespace kinelog::host {

class InputError : public std::runtime_error {
  public:
    /// `file`, and where known 1-based `line` and `column` (0: unknown).
    InputError(std::string file, std::size_t line, std::size_t column, const std::string& what);
    explicit InputError(const std::string& what);

    const std::string& file() const { return file_; }
    std::size_t line() const { return line_; }
    std::size_t column() const { return column_; }

  private:
    std::string file_;
    std::size_t line_ = 0;
    std::size_t column_ = 0;
};

/// A number for a message: at most `digits` significant digits, no trailing zeros
/// ("2.5", "1e+09"), so a message never carries a double's 17 or 300 digits.
std::string message_number(double v, int digits = 6);

/// "file:line:column: what" with the parts that are known.
std::string format_location(const std::string& file, std::size_t line, std::size_t column,
                            const std::string& what);

}  // namespace kinelog::host
