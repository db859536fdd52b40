// kinelog compare REF EST: the paper's Table 2 for one trial.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "kinelog/host/compare.hpp"
#include "kinelog/host/input_error.hpp"
#include "kinelog/host/kinematics_csv.hpp"
#include "verb.hpp"

namespace {

int run_compare(int argc, char** argv) {
    CLI::App app{
        "Compares two kinematics CSV files, a reference REF (e.g. from `kinelog reference`) and an\n"
        "estimate EST (e.g. from `kinelog kinematics`), as Table 2 of Mayagoitia et al. (2002):\n"
        "per quantity the RMS difference, that RMS in percent of the reference's peak-to-peak\n"
        "range over the trial, and Kadaba's coefficient of multiple correlation (CMC; printed\n"
        "'undefined' / JSON null when the curves differ more than they vary). EST is first\n"
        "aligned to REF by the cross-correlation of one quantity (the lag is reported: EST at\n"
        "t + lag matches REF at t), then both are linearly interpolated to common times.\n"
        "Only times where both values are known count.",
        argv[0]};
    std::string ref_path, est_path, out_path, align_on;
    std::vector<std::string> quantity_names;
    bool json = false;
    kinelog::host::CompareOptions options;
    app.add_option("REF", ref_path, "reference kinematics CSV")->required();
    app.add_option("EST", est_path, "estimated kinematics CSV")->required();
    app.add_flag("--json", json, "print JSON instead of the text table");
    app.add_option("-o,--output", out_path, "write the table (or JSON) to this file instead of stdout");
    app.add_option("-q,--quantity", quantity_names,
                   "quantity (column name, e.g. knee.angle) to compare; repeatable; default: every "
                   "column known in both files")
        ->expected(1);
    app.add_option("--align-on", align_on,
                   "quantity whose cross-correlation gives the lag (default: shank.angle if "
                   "compared, else the first compared quantity)");
    app.add_option("--max-lag", options.max_lag_s,
                   "largest lag searched in seconds; 0 disables alignment. Keep it under half "
                   "a stride, or a neighbouring stride may match")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    app.add_option("--rate", options.rate_hz,
                   "rate of the common times in Hz (default: the lower of the two files' rates)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--trim", options.trim_s,
                   "seconds left out at both ends of the common span (filter edges)")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }
    auto parse_quantity = [](const std::string& name) {
        const auto q = kinelog::host::quantity_from_name(name);
        if (!q) {
            std::fprintf(stderr, "kinelog compare: '%s' is not a kinematics column (e.g. shank.angle)\n",
                         name.c_str());
        }
        return q;
    };
    for (const std::string& n : quantity_names) {
        const auto q = parse_quantity(n);
        if (!q) return 2;
        options.quantities.push_back(*q);
    }
    if (!align_on.empty()) {
        const auto q = parse_quantity(align_on);
        if (!q) return 2;
        options.align_on = *q;
    }
    try {
        const auto ref = kinelog::host::read_kinematics_csv(ref_path);
        const auto est = kinelog::host::read_kinematics_csv(est_path);
        const auto c = kinelog::host::compare_kinematics(ref, est, options, ref_path, est_path);
        const std::string text = json ? kinelog::host::comparison_json(c, ref_path, est_path)
                                      : kinelog::host::format_comparison(c, ref_path, est_path);
        if (out_path.empty()) {
            std::fwrite(text.data(), 1, text.size(), stdout);
        } else {
            std::ofstream o(out_path, std::ios::binary);
            o << text;
            if (!o) throw kinelog::host::InputError(out_path, 0, 0, "cannot write file");
        }
    } catch (const kinelog::host::InputError& e) {
        std::fprintf(stderr, "kinelog compare: %s\n", e.what());
        return 1;
    }
    return 0;
}

}  // namespace

KINELOG_VERB("compare", "RMS, % of peak-to-peak and CMC of two kinematics CSV files (Table 2)",
             run_compare);
