// kinelog start / kinelog stop: start and stop a recording.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "kinelog/host/usb_cli.hpp"
#include "usage_exit.hpp"
#include "verb.hpp"

namespace {
int run_start_stop(int argc, char** argv, bool start) {
    CLI::App app{start ? "Start a recording (refused, busy, while recording or erasing)."
                       : "Stop the recording (nothing to do when idle).",
                 start ? "kinelog start" : "kinelog stop"};
    std::string device;
    app.add_option("--device", device, kinelog::host::kDeviceOptionHelp);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return kinelog::cli::usage_exit(app, e);
    }
    return kinelog::host::run_with_device(start ? "start" : "stop", device, [&](auto&, auto& client) {
        if (start) client.start_recording();
        else client.stop_recording();
        std::printf("%s\n", kinelog::protocol::device_state_name(client.identify().state));
        return 0;
    });
}
int run_start(int argc, char** argv) { return run_start_stop(argc, argv, true); }
int run_stop(int argc, char** argv) { return run_start_stop(argc, argv, false); }
}  // namespace

KINELOG_VERB("start", "start a recording", run_start);
KINELOG_VERB("stop", "stop the recording", run_stop);
