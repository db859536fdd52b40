// kinelog align SESSION REFERENCE: one timeline for a session and a reference from the
// sync pulses both recorded.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <string>

#include "kinelog/host/input_error.hpp"
#include "kinelog/host/kinematics_csv.hpp"
#include "kinelog/host/sync_align.hpp"
#include "verb.hpp"

namespace {

int run_align(int argc, char** argv) {
    CLI::App app{
        "Puts a logger session and a reference recording on one timeline from the sync pulses\n"
        "both recorded (docs/sync.md). SESSION and REFERENCE are sync edges CSV files: the\n"
        "session's SYNC events on the logger's clock, and the reference's (the file `kinelog\n"
        "trigger` writes, or the optical system's sync channel). Each train is decoded to its\n"
        "place in the code, pulses are matched by place, and reference time = offset +\n"
        "(1 + drift) x session time is fitted by least squares over the shared active edges.\n"
        "Prints offset and drift (ppm) with their standard errors. With --kinematics, writes\n"
        "that session kinematics CSV resampled onto the reference's time base.",
        argv[0]};
    std::string session_path, reference_path, kinematics_path, out_path;
    bool json = false;
    kinelog::host::AlignOptions options;
    app.add_option("SESSION", session_path, "sync edges CSV of the session (logger clock)")->required();
    app.add_option("REFERENCE", reference_path, "sync edges CSV of the reference (its own clock)")
        ->required();
    app.add_option("-k,--kinematics", kinematics_path,
                   "session kinematics CSV (logger clock) to resample onto the reference clock");
    app.add_option("-o,--output", out_path,
                   "where the resampled kinematics CSV goes (required with --kinematics)");
    app.add_flag("--json", json, "print the figures as JSON");
    app.add_option("--min-shared", options.min_shared,
                   "fewest pulses both recordings must share (at least 3)")
        ->capture_default_str()
        ->check(CLI::Range(3, 1000000));
    app.add_option("--max-residual", options.max_residual_periods,
                   "largest accepted residual of one pulse, in periods")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }
    if (!kinematics_path.empty() && out_path.empty()) {
        std::fprintf(stderr, "kinelog align: --kinematics needs --output\n");
        return 2;
    }
    try {
        const auto session = kinelog::host::read_sync_edges_csv(session_path);
        const auto reference = kinelog::host::read_sync_edges_csv(reference_path);
        const auto a =
            kinelog::host::align_sync(session, reference, options, session_path, reference_path);
        const std::string text =
            json ? kinelog::host::alignment_json(a) : kinelog::host::format_alignment(a);
        std::fwrite(text.data(), 1, text.size(), stdout);
        if (!kinematics_path.empty()) {
            const auto k = kinelog::host::read_kinematics_csv(kinematics_path);
            const auto r = kinelog::host::resample_to_reference(k, a);
            kinelog::host::write_kinematics_csv(out_path, r);
        }
    } catch (const kinelog::host::InputError& e) {
        std::fprintf(stderr, "kinelog align: %s\n", e.what());
        return 1;
    }
    return 0;
}

}  // namespace

KINELOG_VERB("align", "offset and drift of a session against a reference from sync pulses",
             run_align);
