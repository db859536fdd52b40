#include "verb.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "kinelog/version.hpp"

namespace kinelog::cli {
namespace {

std::vector<Verb>& registry() {
    static std::vector<Verb> list;
    return list;
}

void print_usage(const char* program, const char* description) {
    std::printf("%s %s: %s\n\nUsage: %s <verb> [options]\n       %s <verb> --help\n\nVerbs:\n",
                program, kVersionString, description, program, program);
    std::vector<Verb> sorted(registry().begin(), registry().end());
    std::sort(sorted.begin(), sorted.end(),
              [](const Verb& a, const Verb& b) { return std::strcmp(a.name, b.name) < 0; });
    for (const Verb& v : sorted) std::printf("  %-12s %s\n", v.name, v.summary);
    std::printf("\nSee docs/cli.md for every verb's options, inputs and outputs.\n");
}

}  // namespace

void register_verb(const Verb& verb) { registry().push_back(verb); }

std::span<const Verb> verbs() { return registry(); }

int dispatch(const char* program, const char* description, int argc, char** argv) {
    if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
        std::strcmp(argv[1], "help") == 0) {
        print_usage(program, description);
        return argc < 2 ? 2 : 0;
    }
    if (std::strcmp(argv[1], "--version") == 0) {
        std::printf("%s %s\n", program, kVersionString);
        return 0;
    }
    for (const Verb& v : registry()) {
        if (std::strcmp(v.name, argv[1]) == 0) {
            std::string verb_name = std::string(program) + " " + v.name;
            std::vector<char*> args(argv + 1, argv + argc);
            args[0] = verb_name.data();
            return v.run(static_cast<int>(args.size()), args.data());
        }
    }
    std::fprintf(stderr, "%s: unknown verb '%s' (try '%s --help')\n", program, argv[1], program);
    return 2;
}

}  // namespace kinelog::cli
