// The request parameters as one table: each key with the values it takes, its default and its
// meaning. parseParams (params.h) reads a query or probe-sh's options through it, and the
// server's OpenAPI description is built from it, so that what is documented is what is parsed.
#pragma once

#include <string_view>
#include <vector>

#include "probe/params.h"

namespace probe {

struct ParamSpec {
    std::string_view key;
    // An enumeration: the words it takes. Empty for a number.
    std::vector<std::string_view> values;
    // A number: its range, both ends included unless `exclusiveMinimum`.
    double minimum = 0, maximum = 0;
    bool exclusiveMinimum = false;
    std::string_view defaultValue;
    // What a refusal says after "use ": for a number, its range in words; for an enumeration
    // it is the words joined by '|'.
    std::string_view allowed;
    std::string_view description;
    // Sets the parsed value: `value` is one of `values`, or `number` is in the range.
    void (*set)(RequestParams& params, std::string_view value, double number) = nullptr;
    // A parameter that was removed: why, and what to use instead. Its old default is still taken
    // (and changes nothing); any other value is refused with this text.
    std::string_view removed = {};

    bool isNumber() const { return values.empty(); }
};

// Every parameter, in the order of the canonical key (canonicalParams), then `format`.
const std::vector<ParamSpec>& paramTable();
// The row of `key`, or nullptr.
const ParamSpec* findParam(std::string_view key);

}  // namespace probe
