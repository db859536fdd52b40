// kinelog compare REF EST: the paper's Table 2 for one trial.
#include "kinelog/host/compare.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "kinelog/host/input_error.hpp"
#include "kinelog/host/kinematics_csv.hpp"
#include "kinelog/host/paper_results.hpp"
#include "kinelog/host/sync_align.hpp"
#include "usage_exit.hpp"
#include "verb.hpp"

namespace {

namespace paper = kinelog::host::paper;

const kinelog::host::QuantityComparison* row_of(const kinelog::host::Comparison& c,
                                                kinelog::host::KinematicsQuantity q) {
    for (const auto& r : c.rows)
        if (r.quantity == q) return &r;
    return nullptr;
}

// The paper's Table 2 row beside this comparison: per quantity the paper's RMS and CMC,
// this trial's, and whether this trial is at or better than the paper in both.
std::string paper_text(const kinelog::host::Comparison& c, const paper::Table2Row& p) {
    std::string out;
    char line[200];
    std::snprintf(
        line, sizeof line,
        "\nthe paper's Table 2 at %.1f km/h (Mayagoitia et al. 2002, mean of 10 subjects):\n"
        "%-12s %10s %8s %12s %8s  %s\n",
        p.speed_kmh, "quantity", "paper RMS", "CMC", "this RMS", "CMC", "at or better");
    out += line;
    for (std::size_t k = 0; k < paper::kTableQuantities.size(); ++k) {
        const auto q = paper::kTableQuantities[k];
        const auto* r = row_of(c, q);
        if (r == nullptr) continue;
        const bool rms_ok = r->rms <= p.values[k].rms;
        const bool cmc_ok = r->cmc && *r->cmc >= p.values[k].cmc;
        char cmc[16] = "undefined";
        if (r->cmc) std::snprintf(cmc, sizeof cmc, "%.4f", *r->cmc);
        std::snprintf(line, sizeof line, "%-12s %10.4g %8.3f %12.4g %8s  %s\n",
                      std::string(kinelog::host::name_of(q)).c_str(), p.values[k].rms,
                      p.values[k].cmc, r->rms, cmc,
                      rms_ok && cmc_ok
                          ? "yes"
                          : (rms_ok ? "no (CMC)" : (cmc_ok ? "no (RMS)" : "no (RMS, CMC)")));
        out += line;
    }
    return out;
}

nlohmann::json paper_json(const kinelog::host::Comparison& c, const paper::Table2Row& p) {
    nlohmann::json j;
    j["source"] = "Mayagoitia, Nene & Veltink (2002), Table 2";
    j["speed_kmh"] = p.speed_kmh;
    j["quantities"] = nlohmann::json::array();
    for (std::size_t k = 0; k < paper::kTableQuantities.size(); ++k) {
        const auto q = paper::kTableQuantities[k];
        nlohmann::json e;
        e["quantity"] = std::string(kinelog::host::name_of(q));
        e["rms"] = p.values[k].rms;
        e["cmc"] = p.values[k].cmc;
        const auto* r = row_of(c, q);
        e["compared"] = r != nullptr;
        if (r != nullptr)
            e["at_or_better"] = r->rms <= p.values[k].rms && r->cmc && *r->cmc >= p.values[k].cmc;
        j["quantities"].push_back(e);
    }
    return j;
}

int run_compare(int argc, char** argv) {
    CLI::App app{
        "Compares two kinematics CSV files, a reference REF (e.g. from `kinelog reference`) and "
        "an\n"
        "estimate EST (e.g. from `kinelog kinematics`), as Table 2 of Mayagoitia et al. (2002):\n"
        "per quantity the RMS difference, that RMS in percent of the reference's mean\n"
        "peak-to-peak range per stride (strides found on REF, see --strides-on; the trial's\n"
        "range when there is no complete stride), and Kadaba's coefficient of multiple\n"
        "correlation (CMC; printed 'undefined' / JSON null when the curves differ more than\n"
        "they vary). EST is first aligned to REF by the cross-correlation of one quantity\n"
        "(the lag is reported: EST at t + lag matches REF at t), then both are linearly\n"
        "interpolated to common times. Only times where both values are known count.\n"
        "Prints the table (or JSON with --json) on stdout, or writes it to -o FILE.",
        argv[0]};
    std::string ref_path, est_path, out_path, align_on, ref_sync_path, est_sync_path, strides_on;
    std::optional<double> paper_speed;
    std::vector<std::string> quantity_names;
    bool json = false;
    kinelog::host::CompareOptions options;
    app.add_option("REF", ref_path, "reference kinematics CSV")->required();
    app.add_option("EST", est_path, "estimated kinematics CSV")->required();
    app.add_flag("--json", json, "print JSON instead of the text table");
    app.add_option("-o,--output", out_path,
                   "write the table (or JSON) to this file instead of stdout (default: stdout)");
    app.add_option("-q,--quantity", quantity_names,
                   "quantity (column name, e.g. knee.angle) to compare; repeatable; default: every "
                   "column known in both files")
        // One value per -q (so that the two files after it stay positional), any number of -q.
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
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
    app.add_option("--strides-on", strides_on,
                   "quantity of REF whose upward mean crossings mark the strides, or 'none'; the "
                   "percent is of REF's mean peak-to-peak per stride, as the paper's (default: "
                   "shank.angle if compared; with no complete stride, the trial's range)");
    app.add_option(
        "--paper", paper_speed,
        "also print the paper's Table 2 at this treadmill speed (km/h: 1.4, 2.1, 2.7, 3.6 "
        "or 4.6) beside this trial's RMS and CMC (default: not printed)");
    app.add_option("--ref-sync", ref_sync_path,
                   "sync edges CSV of the reference's recording (docs/sync.md); with --est-sync, "
                   "EST is put on REF's time base by the sync pulses (offset and drift) instead "
                   "of by cross-correlation");
    app.add_option("--est-sync", est_sync_path,
                   "sync edges CSV of the estimate's session (the logger's SYNC events)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return kinelog::cli::usage_exit(app, e);
    }
    auto parse_quantity = [](const std::string& name) {
        const auto q = kinelog::host::quantity_from_name(name);
        if (!q) {
            std::fprintf(stderr,
                         "kinelog compare: '%s' is not a kinematics column (e.g. shank.angle)\n",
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
    if (strides_on == "none") {
        options.use_strides = false;
    } else if (!strides_on.empty()) {
        const auto q = parse_quantity(strides_on);
        if (!q) return 2;
        options.strides_on = *q;
    }
    std::optional<paper::Table2Row> paper_row;
    if (paper_speed) {
        paper_row = paper::table2_at(*paper_speed);
        if (!paper_row) {
            std::fprintf(
                stderr,
                "kinelog compare: --paper %g: the paper walked 1.4, 2.1, 2.7, 3.6 and 4.6 km/h\n",
                *paper_speed);
            return 2;
        }
    }
    try {
        const auto ref = kinelog::host::read_kinematics_csv(ref_path);
        auto est = kinelog::host::read_kinematics_csv(est_path);
        // Sync pulses on both sides give the time relation directly (offset and drift);
        // otherwise the curves' cross-correlation finds a lag.
        const bool by_sync = !ref_sync_path.empty() && !est_sync_path.empty();
        // Sync events on one side only cannot relate the clocks: say why the fallback.
        std::string fallback_reason;
        if (!ref_sync_path.empty() && est_sync_path.empty())
            fallback_reason = "no sync events for the estimate (--est-sync)";
        else if (ref_sync_path.empty() && !est_sync_path.empty())
            fallback_reason = "no sync events for the reference (--ref-sync)";
        kinelog::host::SyncAlignment sync_alignment;
        if (by_sync) {
            sync_alignment =
                kinelog::host::align_sync(kinelog::host::read_sync_edges_csv(est_sync_path),
                                          kinelog::host::read_sync_edges_csv(ref_sync_path), {},
                                          est_sync_path, ref_sync_path);
            est = kinelog::host::resample_to_reference(est, sync_alignment);
            options.max_lag_s = 0.0;
        }
        const auto c = kinelog::host::compare_kinematics(ref, est, options, ref_path, est_path);
        std::string text;
        if (json) {
            auto j = nlohmann::json::parse(kinelog::host::comparison_json(c, ref_path, est_path));
            j["alignment"] = by_sync ? "sync" : "cross-correlation";
            if (!fallback_reason.empty()) j["alignment_reason"] = fallback_reason;
            if (paper_row) j["paper"] = paper_json(c, *paper_row);
            if (by_sync) {
                j["sync"] = nlohmann::json::parse(kinelog::host::alignment_json(sync_alignment));
            }
            text = j.dump(2) + "\n";
        } else {
            text = kinelog::host::format_comparison(c, ref_path, est_path);
            const std::size_t at = text.find("alignment: ");
            if (at != std::string::npos) {
                const std::size_t end = text.find('\n', at);
                if (by_sync) {
                    char line[200];
                    std::snprintf(
                        line, sizeof line,
                        "alignment: sync pulses, offset %.6f s, drift %.3f ppm (%zu shared pulses)",
                        sync_alignment.offset_s, sync_alignment.drift_ppm,
                        sync_alignment.shared_pulses);
                    text.replace(at, end - at, line);
                } else {
                    text.insert(at + 11, fallback_reason.empty()
                                             ? std::string("cross-correlation ")
                                             : "cross-correlation (" + fallback_reason + ") ");
                }
            }
            if (paper_row) text += paper_text(c, *paper_row);
        }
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
