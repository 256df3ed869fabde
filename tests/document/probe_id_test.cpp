// SHA-256 as hex (document/sha256.h) against the FIPS 180-2 examples, and the probe id rule
// (probe_id.h): one image, its SHA-256; six faces, the SHA-256 of px..nz concatenated.
#include "probe/probe_id.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "probe/error.h"
#include "probe/sha256.h"

namespace probe {
namespace {

TEST(Sha256Hex, MatchesTheStandardsExamples) {
    EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256Hex, OfPartsIsOfTheirConcatenation) {
    const std::vector<std::string_view> parts = {"ab", "", "c"};
    EXPECT_EQ(sha256Hex(parts), sha256Hex("abc"));
    EXPECT_EQ(sha256Hex(std::span<const std::string_view>{}), sha256Hex(""));
}

TEST(Sha256Hex, OfAFileIsOfItsBytes) {
    const std::filesystem::path path = std::filesystem::temp_directory_path() / "probe_id_test.bin";
    std::string bytes(3u << 20, '\0');  // three blocks of the reader, and a byte more
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = char(i * 131 % 251);
    bytes += 'x';
    std::ofstream(path, std::ios::binary) << bytes;
    EXPECT_EQ(sha256HexOfFile(path.string()), sha256Hex(bytes));
    EXPECT_EQ(probeIdOfFile(path.string()), sha256Hex(bytes));
    std::filesystem::remove(path);
    try {
        sha256HexOfFile(path.string());
        ADD_FAILURE() << "a missing file was hashed";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Undecodable);
        EXPECT_EQ(e.code(), "unreadable");
    }
}

TEST(ProbeId, OneImageIsItsSha256SixFacesTheirConcatenationInOrder) {
    const std::string image = "#?RADIANCE\nnot really an image";
    EXPECT_EQ(probeId(std::vector<std::string_view>{image}), sha256Hex(image));
    const std::vector<std::string_view> faces = {"px-bytes", "nx-bytes", "py-bytes",
                                                 "ny-bytes", "pz-bytes", "nz-bytes"};
    EXPECT_EQ(probeId(faces), sha256Hex("px-bytesnx-bytespy-bytesny-bytespz-bytesnz-bytes"));
    const std::vector<std::string_view> swapped = {faces[1], faces[0], faces[2],
                                                   faces[3], faces[4], faces[5]};
    EXPECT_NE(probeId(swapped), probeId(faces)) << "the order of the faces is part of the id";
}

}  // namespace
}  // namespace probe
