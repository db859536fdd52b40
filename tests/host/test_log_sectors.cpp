// The host decoder's judgement of one sector at a time, on sectors laid out byte by byte
// from docs/flash-log-format.md (little-endian fields, CRC-32C of the documented byte
// ranges), not by the firmware's writer: an erased header must be erased throughout, a
// header that fails its CRC makes the sector untrusted, a cleared state word means the
// sector was being reclaimed (its half-erased pages are not damage), and a torn page of a
// sector in use is damage.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "kinelog/crc.hpp"
#include "kinelog/host/log_decoder.hpp"

namespace {

using namespace kinelog::host;

constexpr std::size_t kSector = 4096;
constexpr std::size_t kPage = 256;
constexpr std::size_t kChannels = 11;
constexpr std::uint32_t kSession = 7;

void put16(std::uint8_t* p, std::uint32_t v) {
    p[0] = static_cast<std::uint8_t>(v);
    p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) {
    put16(p, v);
    put16(p + 2, v >> 16);
}

std::uint16_t count_of(std::uint32_t frame, std::size_t channel) {
    return static_cast<std::uint16_t>((frame * 977u + channel * 4099u + 13u) % 65521u);
}

// The sector header of the table "Sector header (32 bytes ...)": magic "KLOG", version 1,
// header size 32, sequence, session, first frame index, session sector, CRC of bytes
// 0..23, state word.
void write_header(std::uint8_t* sector, std::uint32_t sequence, std::uint32_t first_frame,
                  std::uint32_t session_sector, std::uint32_t state) {
    const std::uint8_t magic[4] = {0x4B, 0x4C, 0x4F, 0x47};
    for (int i = 0; i < 4; ++i) sector[i] = magic[i];
    put16(sector + 4, 1);
    put16(sector + 6, 32);
    put32(sector + 8, sequence);
    put32(sector + 12, kSession);
    put32(sector + 16, first_frame);
    put32(sector + 20, session_sector);
    put32(sector + 24, kinelog::crc::crc32c(sector, 24));
    put32(sector + 28, state);
}

// A samples record (type 2, encoding 2 = le16) of `frames` frames from `first` at `at`;
// CRC-32C of bytes 0..3 and 8..length-1. Returns its length.
std::size_t write_samples(std::uint8_t* at, std::uint32_t first, std::uint32_t frames) {
    const std::size_t length = 8 + 8 + frames * kChannels * 2;
    at[0] = 2;
    at[1] = 0;
    put16(at + 2, static_cast<std::uint32_t>(length));
    put32(at + 8, first);
    put16(at + 12, frames);
    at[14] = kChannels;
    at[15] = 2;
    for (std::uint32_t f = 0; f < frames; ++f)
        for (std::size_t c = 0; c < kChannels; ++c)
            put16(at + 16 + (f * kChannels + c) * 2, count_of(first + f, c));
    kinelog::crc::Crc32c crc;
    crc.update(at, 4).update(at + 8, length - 8);
    put32(at + 4, crc.value());
    return length;
}

// A sector of the session: 9 frames in page 0 (after the header), 10 in each of
// `pages` - 1 further pages, the rest erased. Returns the frames written.
std::uint32_t fill_sector(std::uint8_t* sector, std::uint32_t sequence, std::uint32_t first,
                          std::uint32_t session_sector, std::uint32_t pages,
                          std::uint32_t state = 0xFFFFFFFFu) {
    write_header(sector, sequence, first, session_sector, state);
    std::uint32_t n = first;
    write_samples(sector + 32, n, 9);
    n += 9;
    for (std::uint32_t p = 1; p < pages; ++p) {
        write_samples(sector + p * kPage, n, 10);
        n += 10;
    }
    return n - first;
}

std::vector<std::uint8_t> erased_image(std::size_t sectors) {
    return std::vector<std::uint8_t>(sectors * kSector, 0xFF);
}

bool has_problem(const DecodedLog& log, std::uint32_t sector, const std::string& text) {
    for (const SectorProblem& p : log.problems)
        if (p.sector == sector && p.what.find(text) != std::string::npos) return true;
    return false;
}

void expect_frames(const DecodedSession& s, std::uint32_t first, std::uint32_t count) {
    ASSERT_EQ(s.frames.size(), count);
    for (std::uint32_t i = 0; i < count; ++i) {
        ASSERT_EQ(s.frame_index[i], first + i);
        for (std::size_t c = 0; c < kChannels; ++c)
            ASSERT_EQ(s.frames[i].counts[c], count_of(first + i, c)) << i << " " << c;
    }
}

TEST(LogSectors, TheHandLaidSectorDecodesAsWritten) {
    auto img = erased_image(2);
    const std::uint32_t n = fill_sector(img.data(), 0, 0, 0, 16);
    const DecodedLog log = decode_log(img);
    EXPECT_TRUE(log.problems.empty());
    EXPECT_EQ(log.valid_sectors, 1u);
    EXPECT_EQ(log.erased_sectors, 1u);
    ASSERT_EQ(log.sessions.size(), 1u);
    expect_frames(log.sessions[0], 0, n);
    EXPECT_EQ(n, 159u);
}

// An erased header (32 bytes of 0xFF) over a body that is not all 0xFF: an erase cut
// short, or damage. Damaged, never blank, whichever single byte is left programmed.
TEST(LogSectors, AnErasedHeaderOverDataIsDamagedNotBlank) {
    for (const std::size_t at : {std::size_t{32}, std::size_t{5 * kPage + 77}, kSector - 1}) {
        auto img = erased_image(3);
        fill_sector(img.data(), 0, 0, 0, 4);
        img[kSector + at] = 0xFE;  // one bit of sector 1 still programmed
        const DecodedLog log = decode_log(img);
        EXPECT_EQ(log.damaged_sectors, 1u) << at;
        EXPECT_EQ(log.erased_sectors, 1u) << at;  // sector 2 only
        EXPECT_TRUE(has_problem(log, 1, "header erased but the sector holds data")) << at;
    }
    // A whole sector's records behind an erased header: skipped, not read into the session.
    auto img = erased_image(2);
    fill_sector(img.data() + kSector, 1, 0, 0, 16);
    for (std::size_t i = 0; i < 32; ++i) img[kSector + i] = 0xFF;
    const DecodedLog log = decode_log(img);
    EXPECT_EQ(log.damaged_sectors, 1u);
    EXPECT_EQ(log.erased_sectors, 1u);
    EXPECT_TRUE(log.sessions.empty());
}

// A header that is not all 0xFF but fails magic or CRC: the whole sector is untrusted.
TEST(LogSectors, AHeaderFailingItsCrcOrMagicMakesTheSectorUntrusted) {
    auto img = erased_image(3);
    const std::uint32_t n0 = fill_sector(img.data(), 0, 0, 0, 16);
    fill_sector(img.data() + kSector, 1, n0, 1, 16);
    fill_sector(img.data() + 2 * kSector, 2, 2 * n0, 2, 16);
    img[kSector + 16] ^= 0x01;    // sector 1: first_frame_index, covered by the CRC
    img[2 * kSector + 0] = 0xFF;  // sector 2: magic's first byte erased
    const DecodedLog log = decode_log(img);
    EXPECT_EQ(log.valid_sectors, 1u);
    EXPECT_EQ(log.damaged_sectors, 2u);
    EXPECT_TRUE(has_problem(log, 1, "header CRC mismatch"));
    EXPECT_TRUE(has_problem(log, 2, "bad magic"));
    ASSERT_EQ(log.sessions.size(), 1u);
    expect_frames(log.sessions[0], 0, n0);
}

// The erase of a sector being reclaimed cut short: header intact with its state word
// cleared, a page half erased (bits on their way to 1), the pages after it erased. The
// intact pages are read; the half-erased page is reclaimed space, not a damaged page.
TEST(LogSectors, AHalfErasedReclaimedSectorIsReadAsFarAsIntactWithoutDamage) {
    for (const std::uint32_t state : {0x00000000u, 0xFFFF0000u}) {
        auto img = erased_image(2);
        fill_sector(img.data(), 0, 0, 0, 8, state);
        std::uint8_t* torn = img.data() + 4 * kPage;
        for (std::size_t i = 0; i < kPage; i += 2) torn[i] |= 0xF0;
        for (std::size_t i = 5 * kPage; i < 8 * kPage; ++i) img[i] = 0xFF;
        const DecodedLog log = decode_log(img);
        EXPECT_EQ(log.reclaimed_sectors, 1u) << std::hex << state;
        EXPECT_EQ(log.damaged_pages, 0u) << std::hex << state;
        EXPECT_EQ(log.damaged_sectors, 0u);
        EXPECT_TRUE(has_problem(log, 0, "marked for erase"));
        ASSERT_EQ(log.sessions.size(), 1u);
        EXPECT_EQ(log.sessions[0].damaged_pages, 0u);
        expect_frames(log.sessions[0], 0, 9 + 3 * 10);  // pages 0..3
    }
}

// The same torn page in a sector in use (state 0xFFFFFFFF) is damage: counted and
// reported at its page, the other pages still read.
TEST(LogSectors, AHalfErasedPageOfASectorInUseIsDamage) {
    auto img = erased_image(2);
    fill_sector(img.data(), 0, 0, 0, 8);
    std::uint8_t* torn = img.data() + 4 * kPage;
    for (std::size_t i = 0; i < kPage; i += 2) torn[i] |= 0xF0;
    const DecodedLog log = decode_log(img);
    EXPECT_EQ(log.reclaimed_sectors, 0u);
    EXPECT_EQ(log.damaged_pages, 1u);
    bool at_page_4 = false;
    for (const SectorProblem& p : log.problems) at_page_4 |= p.sector == 0 && p.page == 4;
    EXPECT_TRUE(at_page_4);
    ASSERT_EQ(log.sessions.size(), 1u);
    EXPECT_EQ(log.sessions[0].damaged_pages, 1u);
    EXPECT_EQ(log.sessions[0].frames.size(), 9u + 6u * 10u);  // pages 0..3 and 5..7
}

}  // namespace
