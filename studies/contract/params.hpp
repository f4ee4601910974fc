// Reading a kind's parameters into its typed Params, once, next to its schema: a Params struct holds
// one member per schema property, its default the schema's default, and its from_json reads each
// member with read(). The run's parameters already satisfy the kind's schema (types, ranges,
// required fields), so read() only copies: an absent field keeps the member's default, an optional
// member stays empty.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>

namespace beamride::studies {

template <class T>
void read(const nlohmann::json& params, const char* key, T& member) {
  if (auto it = params.find(key); it != params.end()) member = it->template get<T>();
}

template <class T>
void read(const nlohmann::json& params, const char* key, std::optional<T>& member) {
  if (auto it = params.find(key); it != params.end()) member = it->template get<T>();
}

}  // namespace beamride::studies
