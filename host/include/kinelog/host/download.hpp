// Downloading sessions (or the whole log image) from a logger into files: every chunk
// CRC-checked by the protocol before it is written, partial files kept as FILE.part and
// resumed from their length, finished files never overwritten without being asked.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "kinelog/host/device_client.hpp"

namespace kinelog::host {

struct DownloadOptions {
    std::filesystem::path directory = ".";
    /// Session ids to fetch; empty: all.
    std::vector<std::uint32_t> sessions;
    /// Instead of sessions: the whole log area into this file (a flash image).
    std::optional<std::filesystem::path> image;
    bool overwrite = false;
    bool progress = true;  // progress lines on stderr
};

struct DownloadSummary {
    std::uint64_t bytes = 0;      // fetched in this run (not counting resumed parts)
    double seconds = 0;
    std::size_t files_written = 0;
    std::size_t files_skipped = 0;  // already complete
    std::size_t files_resumed = 0;
};

/// The file a session downloads into: DIRECTORY/session-ID.klog.
std::filesystem::path session_file(const std::filesystem::path& directory, std::uint32_t id);

/// Throws DeviceGone (partial data kept), DeviceError, ProtocolError or InputError.
DownloadSummary download(DeviceClient& client, const DownloadOptions& options);

}  // namespace kinelog::host
