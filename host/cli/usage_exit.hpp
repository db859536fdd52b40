// The exit status of a verb whose options did not parse: 0 for --help (CLI11 reports it
// as a "parse error" with status 0), 2 for every usage error, as docs/cli.md promises.
#pragma once

#include <CLI/CLI.hpp>

namespace kinelog::cli {

inline int usage_exit(const CLI::App& app, const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
}

}  // namespace kinelog::cli
