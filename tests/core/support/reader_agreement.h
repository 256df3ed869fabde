// Our readers (Radiance, OpenEXR) against OpenImageIO, their oracle: the outcome of a decode
// (the floats and counts, or the error's kind, code and words) and of an analysis, compared
// bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "bytes.h"
#include "probe/decode.h"
#include "probe/error.h"
#include "probe/probe.h"

namespace probe_test {

// Outcome of a decode: the floats and counts, or the error's kind, code and words.
struct Outcome {
    bool ok = false;
    probe::Decoded decoded;
    probe::ErrorKind kind = probe::ErrorKind::Internal;
    std::string code, message;
};

inline Outcome decodeWith(const Bytes& b, const probe::DecodeOptions& options) {
    Outcome o;
    try {
        o.decoded = probe::decodeImage(span(b), options);
        o.ok = true;
    } catch (const probe::Error& e) {
        o.kind = e.kind();
        o.code = e.code();
        o.message = e.what();
    }
    return o;
}

inline void expectSameBits(const probe::Decoded& a, const probe::Decoded& b,
                           const std::string& what) {
    ASSERT_EQ(a.image.width, b.image.width) << what;
    ASSERT_EQ(a.image.height, b.image.height) << what;
    ASSERT_EQ(a.image.rgb.size(), b.image.rgb.size()) << what;
    EXPECT_EQ(0, std::memcmp(a.image.rgb.data(), b.image.rgb.data(), a.image.rgb.size() * 4))
        << what;
    EXPECT_EQ(a.header.width, b.header.width) << what;
    EXPECT_EQ(a.header.height, b.header.height) << what;
    EXPECT_EQ(a.header.channels, b.header.channels) << what;
    EXPECT_EQ(a.header.format, b.header.format) << what;
    EXPECT_EQ(a.counts.negative, b.counts.negative) << what;
    EXPECT_EQ(a.counts.nonfinite, b.counts.nonfinite) << what;
}

// The same outcome: the same bits, or the same refusal.
inline void expectSameOutcome(const Outcome& got, const Outcome& want, const std::string& what) {
    ASSERT_EQ(got.ok, want.ok) << what << ": " << got.message << " / " << want.message;
    if (got.ok) {
        expectSameBits(got.decoded, want.decoded, what);
    } else {
        EXPECT_EQ(got.kind, want.kind) << what;
        EXPECT_EQ(got.code, want.code) << what;
        EXPECT_EQ(got.message, want.message) << what;
    }
}

// Every number of the document that the pixels decide, bit for bit.
inline void expectSameAnalysis(const probe::ProbeResult& got, const probe::ProbeResult& want,
                               const std::string& what) {
    ASSERT_EQ(got.radiance.L.size(), want.radiance.L.size()) << what;
    for (std::size_t k = 0; k < want.radiance.L.size(); ++k)
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(got.radiance.L[k][c], want.radiance.L[k][c]) << what << " L" << k;
            EXPECT_EQ(got.irradiance.E[k][c], want.irradiance.E[k][c]) << what;
        }
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            EXPECT_EQ(got.matrices.r[i][j], want.matrices.r[i][j]) << what;
            EXPECT_EQ(got.matrices.g[i][j], want.matrices.g[i][j]) << what;
            EXPECT_EQ(got.matrices.b[i][j], want.matrices.b[i][j]) << what;
        }
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(got.stats.min[c], want.stats.min[c]) << what;
        EXPECT_EQ(got.stats.max[c], want.stats.max[c]) << what;
        EXPECT_EQ(got.stats.mean[c], want.stats.mean[c]) << what;
        EXPECT_EQ(got.stats.peakDirection[c], want.stats.peakDirection[c]) << what;
        EXPECT_EQ(got.stats.dominantDirection[c], want.stats.dominantDirection[c]) << what;
    }
    EXPECT_EQ(got.width, want.width) << what;
    EXPECT_EQ(got.height, want.height) << what;
    EXPECT_EQ(got.layout.layout, want.layout.layout) << what;
    EXPECT_EQ(got.stats.counts.negative, want.stats.counts.negative) << what;
    EXPECT_EQ(got.stats.counts.nonfinite, want.stats.counts.nonfinite) << what;
    EXPECT_EQ(got.stats.peakLuminance, want.stats.peakLuminance) << what;
    EXPECT_EQ(got.stats.solidAngleSum, want.stats.solidAngleSum) << what;
    EXPECT_EQ(got.exposure.ev, want.exposure.ev) << what;
    for (int n = 0; n <= probe::kMaxOrder; ++n) {
        EXPECT_EQ(got.stats.irradianceError.byOrder[n].mean,
                  want.stats.irradianceError.byOrder[n].mean)
            << what;
        EXPECT_EQ(got.stats.irradianceError.byOrder[n].max,
                  want.stats.irradianceError.byOrder[n].max)
            << what;
    }
}

}  // namespace probe_test
