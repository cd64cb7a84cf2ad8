// The closed sets of the C++ API (enum classes) by the names Python passes: one table
// per enum, read both ways, and one message per bad name, naming the argument and value.
// The core itself takes only the enums.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

#include "gearcore/batch.hpp"
#include "gearcore/elements/clearance.hpp"
#include "gearcore/moments.hpp"
#include "gearcore/stick_slip.hpp"

namespace gearcore::bindings {

inline constexpr std::pair<const char*, ContactLaw> kContactLaws[] = {
    {"elastobacklash", ContactLaw::elastobacklash},
    {"kelvin_voigt", ContactLaw::kelvin_voigt},
};

inline constexpr std::pair<const char*, FrictionLaw> kFrictionLaws[] = {
    {"tanh", FrictionLaw::tanh},
    {"stick_slip", FrictionLaw::stick_slip},
};

inline constexpr std::pair<const char*, ReducerKind> kReducerKinds[] = {
    {"rms", ReducerKind::rms},
    {"scaled_rms", ReducerKind::scaled_rms},
    {"peak", ReducerKind::peak},
    {"crest_factor", ReducerKind::crest_factor},
    {"kurtosis", ReducerKind::kurtosis},
    {"impacts", ReducerKind::impacts},
    {"impact_rate", ReducerKind::impact_rate},
    {"impact_energy_rate", ReducerKind::impact_energy_rate},
    {"impact_impulse_rate", ReducerKind::impact_impulse_rate},
    {"free_flight_fraction", ReducerKind::free_flight_fraction},
};

// The names of gearcore.signal's statistics.
inline constexpr std::pair<const char*, signal::Statistic> kStatistics[] = {
    {"mean", signal::Statistic::mean},
    {"var", signal::Statistic::variance},
    {"std", signal::Statistic::standard_deviation},
    {"rms", signal::Statistic::rms},
    {"peak", signal::Statistic::peak},
    {"peak_to_peak", signal::Statistic::peak_to_peak},
    {"crest_factor", signal::Statistic::crest_factor},
    {"skewness", signal::Statistic::skewness},
    {"kurtosis", signal::Statistic::kurtosis},
};

// The entry of `table` named `name`, or nullptr.
template <class Enum, std::size_t N>
const Enum* find_named(const std::pair<const char*, Enum> (&table)[N], const std::string& name) {
    for (const auto& entry : table)
        if (name == entry.first) return &entry.second;
    return nullptr;
}

template <class Enum, std::size_t N>
const char* name_of(const std::pair<const char*, Enum> (&table)[N], Enum value) {
    for (const auto& [name, v] : table)
        if (v == value) return name;
    return table[0].first;
}

inline ContactLaw parse_contact_law(const std::string& law) {
    if (const ContactLaw* found = find_named(kContactLaws, law)) return *found;
    throw std::invalid_argument("law must be 'elastobacklash' or 'kelvin_voigt', got '" + law +
                                "'");
}

inline const char* contact_law_name(ContactLaw law) { return name_of(kContactLaws, law); }

inline FrictionLaw parse_friction_law(const std::string& law) {
    if (const FrictionLaw* found = find_named(kFrictionLaws, law)) return *found;
    throw std::invalid_argument("friction_law must be 'tanh' or 'stick_slip', got '" + law + "'");
}

inline signal::Statistic parse_statistic(const std::string& name) {
    if (const signal::Statistic* found = find_named(kStatistics, name)) return *found;
    throw std::invalid_argument("unknown statistic '" + name + "'");
}

inline ReducerKind parse_reducer_kind(const std::string& kind) {
    if (const ReducerKind* found = find_named(kReducerKinds, kind)) return *found;
    throw std::invalid_argument("reducer kind '" + kind + "' is unknown");
}

}  // namespace gearcore::bindings
