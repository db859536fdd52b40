// kinelog config: shows or changes the logger's recording configuration.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>

#include "kinelog/host/input_error.hpp"
#include "kinelog/host/usb_cli.hpp"
#include "usage_exit.hpp"
#include "verb.hpp"

namespace {
int run_config(int argc, char** argv) {
    CLI::App app{"Prints the attached logger's recording configuration on stdout (rate, ring "
                 "policy, leg, shank and thigh r1/r2 in mm, subject), one field a line. With any "
                 "of the options below it first changes those fields in the logger (the others "
                 "stay) and prints the configuration read back from it. Distances are from the "
                 "proximal joint centre, in mm. Refused (busy) while recording; invalid values "
                 "are refused by the logger (bad argument, exit status 1).",
                 "kinelog config"};
    std::string device, ring, leg, subject;
    int rate = -1;
    double shank_r1 = -1, shank_r2 = -1, thigh_r1 = -1, thigh_r2 = -1;
    app.add_option("--device", device, kinelog::host::kDeviceOptionHelp);
    app.add_option("--rate", rate, "sample rate, Hz (10..1000) (default: unchanged)");
    app.add_option("--ring", ring, "when the log is full: stop or overwrite (the oldest) (default: unchanged)");
    app.add_option("--leg", leg, "left or right (default: unchanged)");
    app.add_option("--shank-r1", shank_r1, "shank point 1 distance from the knee, mm (default: unchanged)");
    app.add_option("--shank-r2", shank_r2, "shank point 2 distance from the knee, mm (default: unchanged)");
    app.add_option("--thigh-r1", thigh_r1, "thigh point 1 distance from the hip, mm (default: unchanged)");
    app.add_option("--thigh-r2", thigh_r2, "thigh point 2 distance from the hip, mm (default: unchanged)");
    app.add_option("--subject", subject, "subject label (printable ASCII, at most 24 characters) (default: unchanged)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return kinelog::cli::usage_exit(app, e);
    }
    return kinelog::host::run_with_device("config", device, [&](auto&, auto& client) {
        using namespace kinelog::protocol;
        Config c = client.get_config();
        bool change = false;
        auto dmm = [](double mm) { return static_cast<std::uint16_t>(mm * 10.0 + 0.5); };
        auto check_mm = [](double mm, const char* what) {
            if (mm <= 0 || mm > kMaxPositionDmm / 10.0)
                throw kinelog::host::InputError(std::string("--") + what + " must be in (0, 600] mm");
        };
        if (rate >= 0) { c.sample_rate_hz = static_cast<std::uint16_t>(rate); change = true; }
        if (!ring.empty()) {
            if (ring == "stop") c.ring_policy = RingPolicy::stop_when_full;
            else if (ring == "overwrite") c.ring_policy = RingPolicy::overwrite_oldest;
            else throw kinelog::host::InputError("--ring must be stop or overwrite, not '" + ring + "'");
            change = true;
        }
        if (!leg.empty()) {
            if (leg == "left") c.leg = Leg::left;
            else if (leg == "right") c.leg = Leg::right;
            else throw kinelog::host::InputError("--leg must be left or right, not '" + leg + "'");
            change = true;
        }
        if (shank_r1 >= 0) { check_mm(shank_r1, "shank-r1"); c.geometry.shank_r1_dmm = dmm(shank_r1); change = true; }
        if (shank_r2 >= 0) { check_mm(shank_r2, "shank-r2"); c.geometry.shank_r2_dmm = dmm(shank_r2); change = true; }
        if (thigh_r1 >= 0) { check_mm(thigh_r1, "thigh-r1"); c.geometry.thigh_r1_dmm = dmm(thigh_r1); change = true; }
        if (thigh_r2 >= 0) { check_mm(thigh_r2, "thigh-r2"); c.geometry.thigh_r2_dmm = dmm(thigh_r2); change = true; }
        if (app.count("--subject")) {
            if (subject.size() > kSubjectLabelLength)
                throw kinelog::host::InputError("--subject is longer than 24 characters");
            c.subject.fill('\0');
            std::memcpy(c.subject.data(), subject.data(), subject.size());
            change = true;
        }
        if (change) {
            client.set_config(c);
            c = client.get_config();
        }
        std::printf("rate %u Hz\nring %s\nleg %s\nshank r1 %.1f mm r2 %.1f mm\nthigh r1 %.1f mm r2 %.1f mm\nsubject '%s'\n",
                    c.sample_rate_hz, c.ring_policy == RingPolicy::overwrite_oldest ? "overwrite" : "stop",
                    c.leg == Leg::left ? "left" : "right", c.geometry.shank_r1_dmm / 10.0,
                    c.geometry.shank_r2_dmm / 10.0, c.geometry.thigh_r1_dmm / 10.0,
                    c.geometry.thigh_r2_dmm / 10.0, c.subject.data());
        return 0;
    });
}
}  // namespace

KINELOG_VERB("config", "show or change the logger's recording configuration", run_config);
