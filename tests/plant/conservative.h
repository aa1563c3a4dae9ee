// Shared test configuration: all damping and excitation off, elastic drum soil, tyres on rigid ground.
#pragma once
#include <string>
#include <utility>
#include <vector>

inline std::vector<std::pair<std::string, std::string>> conservative_overrides() {
  return {{"seat.c_s_Nspm", "0"},           {"cab_mounts.c_front_Nspm", "0"}, {"cab_mounts.c_rear_Nspm", "0"},
          {"cab_mounts.ch_front_Ns2pm2", "0"}, {"cab_mounts.ch_rear_Ns2pm2", "0"}, {"drum.iso_c_Nspm", "0"},
          {"drum_soil.model", "elastic"},   {"drum_soil.c_es_Nspm", "0"},     {"wheel_soil.enabled", "false"},
          {"wheels.c_Nspm", "0"},           {"exciter.enabled", "false"},     {"road.enabled", "false"}};
}
