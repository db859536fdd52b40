#include "kinelog/host/download.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <set>

#include "kinelog/host/input_error.hpp"
#include "kinelog/host/progress.hpp"
#include "kinelog/host/session_dir.hpp"
#include "kinelog/logfmt.hpp"

namespace kinelog::host {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Job {
    std::string label;
    fs::path path;
    std::uint32_t offset = 0;  // in the log area
    std::uint32_t length = 0;  // may wrap past the end of the log area
    std::optional<std::uint32_t> session_id;
};

/// A partial file must hold the start of the same session: its first sector header
/// names the session (log format v1), so a stale .part is not silently extended.
void check_partial(const fs::path& part, const Job& job, std::uint64_t have) {
    if (!job.session_id || have < logfmt::kSectorHeaderSize) return;
    std::ifstream in(part, std::ios::binary);
    std::array<std::uint8_t, logfmt::kSectorHeaderSize> raw{};
    in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
    logfmt::SectorHeader h{};
    if (!in || logfmt::decode_sector_header(raw.data(), h) != logfmt::HeaderStatus::valid ||
        h.session_id != *job.session_id)
        throw InputError(part.string(), 0, 0,
                         "partial download does not belong to session " +
                             std::to_string(*job.session_id) +
                             " (remove it, or download into another directory)");
}

/// How much of a partial session file can be kept: the longest run of whole pages from
/// its start that check as the log format says (each sector's header valid and naming
/// the session, each page's records whole with their CRCs and the space after the last
/// one erased). A byte changed in the file since it was written is fetched again instead
/// of being kept behind the resumed bytes, and so is the page the unplug cut short. A page the
/// flash itself holds damaged is fetched again too, which costs time, not correctness.
std::uint64_t verified_length(const fs::path& part, const Job& job, std::uint64_t have,
                              std::string& why) {
    if (!job.session_id) return have;  // a whole image holds foreign and erased sectors
    std::ifstream in(part, std::ios::binary);
    std::array<std::uint8_t, logfmt::kPageSize> page{};
    std::uint64_t good = 0;
    while (good + logfmt::kPageSize <= have) {
        if (!in.read(reinterpret_cast<char*>(page.data()), page.size())) {
            why = "unreadable";
            return good;
        }
        const bool first = good % logfmt::kSectorSize == 0;
        if (first) {
            logfmt::SectorHeader h{};
            if (logfmt::decode_sector_header(page.data(), h) != logfmt::HeaderStatus::valid ||
                h.session_id != *job.session_id) {
                why = "a sector header that fails its check";
                return good;
            }
        }
        logfmt::PageReader reader(page.data(), first ? logfmt::kSectorHeaderSize : 0);
        const std::uint8_t* rec = nullptr;
        logfmt::RecordHeader rh{};
        logfmt::RecordStatus rs{};
        while (reader.next(rec, rh, rs)) {
        }
        if (rs != logfmt::RecordStatus::end_of_page) {
            why = std::string("a record: ") + logfmt::to_string(rs);
            return good;
        }
        if (!logfmt::is_erased(page.data() + reader.offset(), page.size() - reader.offset())) {
            why = "programmed bytes after the page's last record";
            return good;
        }
        good += logfmt::kPageSize;
    }
    return good;
}

/// Returns true when the file was fetched now (in whole or finishing a partial file),
/// false when a complete file was already there.
bool fetch(DeviceClient& client, const Job& job, std::uint32_t log_size, const DownloadOptions& o,
           DownloadSummary& summary) {
    fs::path part = job.path;
    part += ".part";
    if (fs::exists(job.path)) {
        const auto size = fs::file_size(job.path);
        if (!o.overwrite) {
            if (size == job.length) {
                if (o.progress)
                    std::fprintf(stderr, "%s: %s is already complete, skipped\n", job.label.c_str(),
                                 job.path.string().c_str());
                ++summary.files_skipped;
                return false;
            }
            throw InputError(job.path.string(), 0, 0,
                             "exists with " + std::to_string(size) + " bytes, the logger has " +
                                 std::to_string(job.length) +
                                 ": not overwriting (use --overwrite to replace it)");
        }
    }
    std::uint64_t have = 0;
    if (fs::exists(part)) {
        have = fs::file_size(part);
        if (have > job.length)
            throw InputError(part.string(), 0, 0,
                             "partial download is longer than the session: remove it");
        check_partial(part, job, have);
        std::string why;
        const std::uint64_t good = verified_length(part, job, have, why);
        if (good < have) {
            // A page cut short by the unplug is fetched again without a word.
            if (o.progress && !why.empty())
                std::fprintf(stderr,
                             "%s: %s: byte %llu on fails its check (%s) and is fetched again\n",
                             job.label.c_str(), part.string().c_str(),
                             static_cast<unsigned long long>(good), why.c_str());
            fs::resize_file(part, good);
            have = good;
        }
        if (have > 0) ++summary.files_resumed;
    }
    std::FILE* out = std::fopen(part.string().c_str(), have > 0 ? "ab" : "wb");
    if (!out) throw InputError(part.string(), 0, 0, "cannot write");
    TransferProgress progress(o.progress, job.label, job.length, have);
    if (o.progress && have > 0)
        std::fprintf(stderr, "%s: resuming at byte %llu of %u\n", job.label.c_str(),
                     static_cast<unsigned long long>(have), static_cast<unsigned>(job.length));
    try {
        while (have < job.length) {
            const std::uint32_t physical =
                static_cast<std::uint32_t>((job.offset + have) % log_size);
            const std::uint64_t left = job.length - have;
            const std::uint64_t to_end = log_size - physical;
            const auto n = static_cast<std::uint32_t>(left < to_end ? left : to_end);
            client.read_log(physical, n, [&](std::uint32_t, std::span<const std::uint8_t> bytes) {
                if (std::fwrite(bytes.data(), 1, bytes.size(), out) != bytes.size())
                    throw InputError(part.string(), 0, 0, "write failed (disk full?)");
                // Flushed chunk by chunk: what the file holds was verified and stays
                // valid for a resume whatever happens next.
                std::fflush(out);
                have += bytes.size();
                progress.add(bytes.size());
            });
        }
    } catch (const DeviceGone& e) {
        std::fclose(out);
        progress.end_line();
        throw DeviceGone(std::string(e.what()) + "; " + std::to_string(have) + " of " +
                         std::to_string(job.length) + " bytes kept in " + part.string() +
                         ": run the same download again to resume");
    } catch (...) {
        std::fclose(out);
        throw;
    }
    if (std::fclose(out) != 0) throw InputError(part.string(), 0, 0, "write failed");
    fs::rename(part, job.path);
    progress.finish();
    summary.bytes += progress.fetched();
    ++summary.files_written;
    return true;
}

}  // namespace

fs::path session_directory(const fs::path& directory, std::uint32_t id) {
    return directory / ("session-" + std::to_string(id));
}

DownloadSummary download(DeviceClient& client, const DownloadOptions& o) {
    const protocol::Identity id = client.identify();
    if (id.state == protocol::DeviceState::recording)
        throw DeviceError("the logger is recording: stop it first (`kinelog stop`)");
    std::vector<Job> jobs;
    if (o.image) {
        jobs.push_back({"image", *o.image, 0, id.flash_size, std::nullopt});
    } else {
        const auto sessions = client.list_sessions();
        std::set<std::uint32_t> wanted(o.sessions.begin(), o.sessions.end());
        for (const auto& s : sessions) {
            if (!wanted.empty() && !wanted.count(s.id)) continue;
            jobs.push_back({"session " + std::to_string(s.id),
                            session_directory(o.directory, s.id) / session_files::data,
                            s.log_offset, s.length, s.id});
            wanted.erase(s.id);
        }
        if (!wanted.empty())
            throw InputError("no session " + std::to_string(*wanted.begin()) +
                             " on the logger (see `kinelog sessions`)");
        if (jobs.empty() && o.progress) std::fprintf(stderr, "the logger holds no sessions\n");
        for (const Job& job : jobs) fs::create_directories(job.path.parent_path());
    }
    DownloadSummary summary;
    const auto start = Clock::now();
    const std::string source = std::string("logger ") + id.serial.data();
    for (const Job& job : jobs) {
        const bool fetched = fetch(client, job, id.flash_size, o, summary);
        if (!job.session_id) continue;
        // The directory's metadata comes from the data just fetched; a complete directory's
        // session.json is kept, since a user may have edited its geometry or subject.
        const fs::path dir = job.path.parent_path();
        DownloadedSession d{dir, {}, fetched};
        if (fetched || !is_session_directory(dir))
            d.metadata = describe_session_directory(dir, source, job.session_id);
        else
            d.metadata = SessionDirectory(dir).metadata();
        summary.sessions.push_back(std::move(d));
    }
    summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return summary;
}

}  // namespace kinelog::host
