// A JSON Schema validator for the subset of draft 2020-12 the project's schemas use:
// type, properties, required, additionalProperties, items, prefixItems, minItems, maxItems, uniqueItems,
// enum, const, minimum, maximum, exclusiveMinimum, exclusiveMaximum, minLength, maxLength,
// format "name", oneOf, anyOf, allOf, if/then/else, $ref to "#/$defs/...",
// description/default/title (ignored).
// - Non-finite numbers (1e999 parses to inf) are always rejected.
// - "integer" means an integer the C++ side can hold exactly: a float counts only up to 2^53 in
//   magnitude, and without an explicit "minimum"/"maximum" the range is that of a 32-bit int (what
//   the kinds read such fields into); bounds on integers are compared exactly, not as doubles.
// - format "name": a letter or digit, then letters, digits, '_', '.', '-' (names of studies and
//   variants). No regular expressions ("pattern" is refused as a schema error): std::regex
//   recurses per character and overflows the stack on long strings.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"

namespace beamride::studies {

// Validates doc against schema; returns every issue found (empty = valid). Paths are JSON
// pointers prefixed by base_path. $ref resolves against root (defaults to schema).
std::vector<InputIssue> validate(const nlohmann::json& schema, const nlohmann::json& doc,
                                 const std::string& base_path = "", const nlohmann::json* root = nullptr);

// Throws InputError(source, issues) when validate finds anything.
void validate_or_throw(const nlohmann::json& schema, const nlohmann::json& doc, const std::string& source);

// Short rendering of a JSON value for "found ..." messages.
std::string describe(const nlohmann::json& value);

}  // namespace beamride::studies
