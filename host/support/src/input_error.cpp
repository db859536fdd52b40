#include "kinelog/host/input_error.hpp"

#include <cstdio>

namespace kinelog::host {

std::string message_number(double v, int digits) {
    char text[32];
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    return text;
}

std::string format_location(const std::string& file, std::size_t line, std::size_t column,
                            const std::string& what) {
    std::string out = file;
    if (line != 0) {
        out += ":" + std::to_string(line);
        if (column != 0) out += ":" + std::to_string(column);
    }
    if (!out.empty()) out += ": ";
    return out + what;
}

InputError::InputError(std::string file, std::size_t line, std::size_t column,
                       const std::string& what)
    : std::runtime_error(format_location(file, line, column, what)),
      file_(std::move(file)),
      line_(line),
      column_(column) {}

InputError::InputError(const std::string& what) : std::runtime_error(what) {}

}  // namespace kinelog::host
