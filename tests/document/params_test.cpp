// document/params.h for the parameters that turn the result: `rotate` and `precision` are
// parsed, refused with the usual words, and enter the cache key only when not the default;
// the removed `tolerance` is refused saying so; `model` and `max_error` likewise, with order
// and sun refused beside model=auto and max_error without it.
#include "probe/params.h"

#include <gtest/gtest.h>

#include "probe/error.h"

namespace probe {
namespace {

std::string refusal(const KeyValues& kv) {
    try {
        parseParams(kv);
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadParameter);
        return e.what();
    }
    ADD_FAILURE() << "accepted " << kv[0].first << "=" << kv[0].second;
    return {};
}

TEST(Params, RotateTakesFiniteDegreesWithinAFullTurn) {
    EXPECT_EQ(parseParams({}).probe.rotateDegrees, 0.0);
    EXPECT_EQ(parseParams({{"rotate", "90"}}).probe.rotateDegrees, 90.0);
    EXPECT_EQ(parseParams({{"rotate", "-360"}}).probe.rotateDegrees, -360.0);
    EXPECT_EQ(parseParams({{"rotate", "360"}}).probe.rotateDegrees, 360.0);
    EXPECT_EQ(parseParams({{"rotate", "12.25"}}).probe.rotateDegrees, 12.25);
    for (const char* bad :
         {"nan", "NaN", "inf", "-inf", "360.0001", "-361", "1e9", "", "ten", "9x", "0x10"}) {
        const std::string message = refusal({{"rotate", bad}});
        EXPECT_NE(message.find("parameter rotate=" + std::string(bad) +
                               " is not allowed; use a finite number of degrees in [-360, 360]"),
                  std::string::npos)
            << message;
    }
    EXPECT_TRUE(isParamKey("rotate"));
}

TEST(Params, RotateEntersTheCanonicalKeyOnlyWhenNotZero) {
    const std::string defaults = canonicalParams(parseParams({}));
    EXPECT_EQ(defaults.find("rotate"), std::string::npos) << defaults;
    EXPECT_EQ(canonicalParams(parseParams({{"rotate", "0"}})), defaults);
    EXPECT_EQ(canonicalParams(parseParams({{"rotate", "-0"}})), defaults);
    const std::string turned = canonicalParams(parseParams({{"rotate", "45.5"}}));
    EXPECT_NE(turned, defaults);
    EXPECT_NE(turned.find("rotate=45.5"), std::string::npos) << turned;
    // What a stored probe keeps reads back to the same key.
    const RequestParams p = parseParams({{"rotate", "-12.5"}});
    EXPECT_EQ(canonicalParams(parseParams(paramsToKeyValues(p))), canonicalParams(p));
}

TEST(Params, ModelAutoTakesMaxErrorAndLeavesTheKeyOfOtherRequestsAlone) {
    const std::string defaults = canonicalParams(parseParams({}));
    EXPECT_EQ(defaults.find("model"), std::string::npos) << defaults;
    EXPECT_EQ(defaults.find("max_error"), std::string::npos) << defaults;
    EXPECT_EQ(canonicalParams(parseParams({{"model", "fixed"}})), defaults);
    const RequestParams p = parseParams({{"model", "auto"}, {"max_error", "0.02"}});
    EXPECT_TRUE(p.probe.autoModel);
    EXPECT_EQ(p.probe.maxError, 0.02);
    // The default key without order (chosen), then model and max_error.
    const std::string key = canonicalParams(p);
    std::string want = defaults;
    want.erase(want.find("order=2&"), 8);
    EXPECT_EQ(key, want + "&model=auto&max_error=0.02");
    EXPECT_NE(canonicalParams(parseParams({{"model", "auto"}, {"max_error", "0.03"}})), key);
    EXPECT_EQ(parseParams({{"model", "auto"}}).probe.maxError, 0.05);
    // What a stored probe keeps reads back to the same key, and a later query over it may
    // change max_error or go back to model=fixed.
    EXPECT_EQ(canonicalParams(parseParams(paramsToKeyValues(p))), key);
    EXPECT_EQ(parseParams({{"max_error", "0.1"}}, p).probe.maxError, 0.1);
    EXPECT_FALSE(parseParams({{"model", "fixed"}}, p).probe.autoModel);
    // order or sun over a stored model=auto choose the model themselves.
    const RequestParams one = parseParams({{"order", "1"}}, p);
    EXPECT_FALSE(one.probe.autoModel);
    EXPECT_EQ(one.probe.order, 1);
    EXPECT_FALSE(parseParams({{"sun", "1"}, {"frame", "paper"}}, p).probe.autoModel);
    EXPECT_THROW(parseParams({{"order", "1"}, {"max_error", "0.1"}}, p), Error);
    EXPECT_TRUE(isParamKey("model"));
    EXPECT_TRUE(isParamKey("max_error"));
}

TEST(Params, ModelRefusals) {
    for (const char* bad : {"0", "-0.1", "1.01", "nan", "inf", "", "x"}) {
        const std::string message = refusal({{"model", "auto"}, {"max_error", bad}});
        EXPECT_NE(message.find("parameter max_error=" + std::string(bad) +
                               " is not allowed; use a relative irradiance error in (0, 1]"),
                  std::string::npos)
            << message;
    }
    EXPECT_NE(refusal({{"model", "smallest"}}).find("use fixed|auto"), std::string::npos);
    EXPECT_NE(refusal({{"max_error", "0.1"}}).find("applies only with model=auto"),
              std::string::npos);
    EXPECT_NE(refusal({{"model", "auto"}, {"order", "1"}})
                  .find("parameter order=1 is not allowed with model=auto"),
              std::string::npos);
    EXPECT_NE(refusal({{"sun", "1"}, {"model", "auto"}})
                  .find("parameter sun=1 is not allowed with model=auto"),
              std::string::npos);
    try {
        parseParams({{"model", "auto"}, {"order", "2"}}, {}, ParamSpelling::Flag);
        ADD_FAILURE() << "accepted --order with --model auto";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("option --order 2 is not allowed with model=auto, "
                                             "which chooses it; leave it out or use --model fixed"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Params, PrecisionTakesFloatOrDouble) {
    EXPECT_EQ(parseParams({}).probe.precision, SumPrecision::Float);
    EXPECT_EQ(parseParams({{"precision", "float"}}).probe.precision, SumPrecision::Float);
    EXPECT_EQ(parseParams({{"precision", "double"}}).probe.precision, SumPrecision::Double);
    for (const char* bad : {"", "Double", "quad", "64", "half"}) {
        const std::string message = refusal({{"precision", bad}});
        EXPECT_NE(message.find("parameter precision=" + std::string(bad) +
                               " is not allowed; use float|double"),
                  std::string::npos)
            << message;
    }
    EXPECT_TRUE(isParamKey("precision"));
}

TEST(Params, PrecisionEntersTheCanonicalKeyOnlyWhenDouble) {
    const std::string defaults = canonicalParams(parseParams({}));
    EXPECT_EQ(defaults.find("precision"), std::string::npos) << defaults;
    EXPECT_EQ(canonicalParams(parseParams({{"precision", "float"}})), defaults);
    const std::string precise = canonicalParams(parseParams({{"precision", "double"}}));
    EXPECT_EQ(precise, defaults + "&precision=double");
    const RequestParams p = parseParams({{"precision", "double"}, {"sun", "1"}});
    EXPECT_EQ(canonicalParams(parseParams(paramsToKeyValues(p))), canonicalParams(p));
}

// `tolerance` was removed: its old default 0 is still taken and changes nothing (the cache key
// included), any other value is refused saying so and what to use; a stored probe's record
// that holds one is still read.
TEST(Params, ToleranceWasRemovedAndSaysSo) {
    const std::string defaults = canonicalParams(parseParams({}));
    EXPECT_NE(defaults.find("tolerance=0"), std::string::npos) << "the keys cached before hold";
    EXPECT_EQ(canonicalParams(parseParams({{"tolerance", "0"}})), defaults);
    for (const char* bad : {"1e-3", "0.01", "1", "-1", "nan", "off", ""}) {
        const std::string message = refusal({{"tolerance", bad}});
        EXPECT_NE(message.find("parameter tolerance=" + std::string(bad) +
                               " is not taken: tolerance was removed"),
                  std::string::npos)
            << message;
        EXPECT_NE(message.find("leave it out"), std::string::npos) << message;
    }
    try {
        parseParams({{"tolerance", "1e-3"}}, {}, ParamSpelling::Flag);
        ADD_FAILURE() << "--tolerance 1e-3 accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("option --tolerance 1e-3 is not taken"),
                  std::string::npos)
            << e.what();
    }
    const RequestParams stored = parseStoredParams({{"order", "1"}, {"tolerance", "1e-3"}});
    EXPECT_EQ(stored.probe.order, 1);
    EXPECT_EQ(canonicalParams(stored), canonicalParams(parseParams({{"order", "1"}})));
    EXPECT_THROW(parseStoredParams({{"order", "9"}}), Error);
}

}  // namespace
}  // namespace probe
