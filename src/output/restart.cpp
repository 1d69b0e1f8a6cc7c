#include "output/restart.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include "core/error.h"
#include "core/serialize.h"
#include "core/signals.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "script/interpreter.h"

namespace talus {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[8] = {'T', 'A', 'L', 'U', 'S', 'R', 'S', 'T'};
constexpr std::uint32_t kVersion = 2;

/// FNV-1a, 64 bits.
std::uint64_t fnv1a(const char* data, std::size_t size, std::uint64_t hash = 14695981039346656037ULL) {
  for (std::size_t k = 0; k < size; ++k) {
    hash ^= static_cast<unsigned char>(data[k]);
    hash *= 1099511628211ULL;
  }
  return hash;
}

std::string encode(const Simulation& sim, bool forces_current) {
  StateWriter out;
  const Domain& domain = sim.domain;
  out.put<std::uint8_t>(domain.created);
  out.put<std::int32_t>(domain.ntypes);
  out.put(domain.lo);
  out.put(domain.hi);
  for (int d = 0; d < 3; ++d) out.put<std::uint8_t>(domain.periodic[d]);
  out.put<std::uint8_t>(sim.atom_style_set);
  out.put<std::int64_t>(sim.step);
  out.put(sim.time);
  out.put(sim.dt);
  out.put<std::int64_t>(sim.lost);
  out.put<std::int64_t>(sim.last_sort_step);
  out.put<std::uint8_t>(forces_current);
  const auto& slots = sim.groups.slots();
  out.put<std::uint64_t>(slots.size());
  for (const auto& name : slots) out.put_string(name);
  const ParticleStore& p = sim.particles;
  out.put_vector(p.id);
  out.put_vector(p.type);
  out.put_vector(p.mask);
  out.put_vector(p.radius);
  out.put_vector(p.density);
  out.put_vector(p.mass);
  out.put_vector(p.inv_mass);
  out.put_vector(p.inv_inertia);
  out.put_vector(p.x);
  out.put_vector(p.v);
  out.put_vector(p.omega);
  out.put_vector(p.f);
  out.put_vector(p.torque);
  out.put_vector(p.frozen);
  out.put_vector(sim.neighbors.saved_contacts());
  std::vector<std::pair<std::string, std::pair<std::string, std::string>>> states;
  for (const auto& fix : sim.fixes) {
    std::string bytes = fix->save_state(sim);
    if (!bytes.empty()) states.push_back({"fix " + fix->id(), {fix->style(), std::move(bytes)}});
  }
  for (const auto& compute : sim.computes) {
    std::string bytes = compute->save_state();
    if (!bytes.empty()) states.push_back({"compute " + compute->id(), {compute->style(), std::move(bytes)}});
  }
  // States read from a restart and not yet taken by a fix or compute are kept.
  for (const auto& [key, state] : sim.pending_states) {
    bool present = false;
    for (const auto& entry : states) present = present || entry.first == key;
    if (!present) states.push_back({key, state});
  }
  out.put<std::uint64_t>(states.size());
  for (const auto& [key, state] : states) {
    out.put_string(key);
    out.put_string(state.first);
    out.put_string(state.second);
  }
  return out.bytes();
}

void decode(const std::string& payload, Simulation& sim, const std::string& what) {
  StateReader in(payload, what);
  Domain& domain = sim.domain;
  domain.created = in.get<std::uint8_t>() != 0;
  domain.ntypes = in.get<std::int32_t>();
  domain.lo = in.get<Vec3>();
  domain.hi = in.get<Vec3>();
  for (int d = 0; d < 3; ++d) domain.periodic[d] = in.get<std::uint8_t>() != 0;
  if (!domain.created || domain.ntypes < 1 || domain.ntypes > 1000) in.corrupt();
  for (int d = 0; d < 3; ++d)
    if (!(domain.hi[d] > domain.lo[d])) in.corrupt();
  sim.atom_style_set = in.get<std::uint8_t>() != 0;
  sim.step = in.get<std::int64_t>();
  sim.time = in.get<double>();
  sim.dt = in.get<double>();
  sim.lost = in.get<std::int64_t>();
  sim.last_sort_step = in.get<std::int64_t>();
  const bool forces_current = in.get<std::uint8_t>() != 0;
  const auto slot_count = in.get<std::uint64_t>();
  if (slot_count < 1 || slot_count > 32) in.corrupt();
  std::vector<std::string> slots;
  for (std::uint64_t k = 0; k < slot_count; ++k) slots.push_back(in.get_string());
  if (slots[0] != "all") in.corrupt();
  sim.groups.set_slots(std::move(slots));
  ParticleStore p;
  p.id = in.get_vector<ParticleStore::Id>();
  const std::uint64_t n = p.id.size();
  p.type = in.get_vector<int>(n);
  p.mask = in.get_vector<unsigned>(n);
  p.radius = in.get_vector<double>(n);
  p.density = in.get_vector<double>(n);
  p.mass = in.get_vector<double>(n);
  p.inv_mass = in.get_vector<double>(n);
  p.inv_inertia = in.get_vector<double>(n);
  p.x = in.get_vector<Vec3>(n);
  p.v = in.get_vector<Vec3>(n);
  p.omega = in.get_vector<Vec3>(n);
  p.f = in.get_vector<Vec3>(n);
  p.torque = in.get_vector<Vec3>(n);
  p.frozen = in.get_vector<std::uint8_t>(n);
  std::unordered_set<ParticleStore::Id> ids;
  const auto finite = [](const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (p.type[i] < 1 || p.type[i] > domain.ntypes || !(p.radius[i] > 0.0) || !std::isfinite(p.radius[i]) ||
        !(p.density[i] > 0.0) || !std::isfinite(p.density[i]) || !finite(p.x[i]) || !finite(p.v[i]) ||
        !finite(p.omega[i]) || !finite(p.f[i]) || !finite(p.torque[i]) || (p.mask[i] & 1u) == 0 ||
        p.frozen[i] > 1 || !ids.insert(p.id[i]).second)
      in.corrupt();
    p.update_mass(i);  // derived, as everywhere else (the same bits as when the file was written)
  }
  sim.particles = std::move(p);
  sim.neighbors.restore_contacts(in.get_vector<SavedContact>());
  const auto state_count = in.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < state_count; ++k) {
    std::string key = in.get_string();
    std::string style = in.get_string();
    std::string bytes = in.get_string();
    sim.pending_states[key] = {std::move(style), std::move(bytes)};
  }
  in.finish();
  sim.forces_current = false;
  sim.have_restored_forces = forces_current;
  sim.restored_particles_hash = particle_state_hash(sim.particles);
}

std::string file_for_step(const std::string& pattern, long long step) {
  std::string name = pattern;
  const auto star = name.find('*');
  if (star != std::string::npos)
    name.replace(star, 1, std::to_string(step));
  else
    name.append(".").append(std::to_string(step));
  return name;
}

}  // namespace

std::uint64_t particle_state_hash(const ParticleStore& p) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::uint64_t h = fnv1a(reinterpret_cast<const char*>(&p.id[i]), sizeof(p.id[i]));
    h = fnv1a(reinterpret_cast<const char*>(&p.type[i]), sizeof(p.type[i]), h);
    h = fnv1a(reinterpret_cast<const char*>(&p.radius[i]), sizeof(double), h);
    h = fnv1a(reinterpret_cast<const char*>(&p.density[i]), sizeof(double), h);
    h = fnv1a(reinterpret_cast<const char*>(&p.x[i]), sizeof(Vec3), h);
    h = fnv1a(reinterpret_cast<const char*>(&p.v[i]), sizeof(Vec3), h);
    h = fnv1a(reinterpret_cast<const char*>(&p.omega[i]), sizeof(Vec3), h);
    h = fnv1a(reinterpret_cast<const char*>(&p.frozen[i]), sizeof(p.frozen[i]), h);
    sum += h;  // a sum: the same for any order of the particles in memory
  }
  return sum;
}

void write_restart_file(const std::string& path, const Simulation& sim, bool forces_current) {
  const std::string payload = encode(sim, forces_current);
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw ScriptError("cannot write the restart file '" + path + "' (does its directory exist?)");
    out.write(kMagic, sizeof kMagic);
    const std::uint32_t version = kVersion;
    const std::uint64_t size = payload.size(), checksum = fnv1a(payload.data(), payload.size());
    out.write(reinterpret_cast<const char*>(&version), sizeof version);
    out.write(reinterpret_cast<const char*>(&size), sizeof size);
    out.write(reinterpret_cast<const char*>(&checksum), sizeof checksum);
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw ScriptError("writing the restart file '" + path + "' failed (disk full?)");
    }
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) throw ScriptError("cannot rename '" + temporary + "' to '" + path + "': " + error.message());
}

void read_restart_file(const std::string& path, Simulation& sim) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScriptError("cannot open the restart file '" + path + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string bytes = buffer.str();
  const std::string what = "restart file '" + path + "'";
  constexpr std::size_t header = sizeof kMagic + sizeof(std::uint32_t) + 2 * sizeof(std::uint64_t);
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw ScriptError(what + " is not a Talus restart file");
  if (bytes.size() < header) throw ScriptError(what + " is truncated or corrupt");
  std::uint32_t version = 0;
  std::uint64_t size = 0, checksum = 0;
  std::memcpy(&version, bytes.data() + 8, sizeof version);
  std::memcpy(&size, bytes.data() + 12, sizeof size);
  std::memcpy(&checksum, bytes.data() + 20, sizeof checksum);
  if (version != kVersion)
    throw ScriptError(what + " has format version " + std::to_string(version) +
                      "; this Talus reads version " + std::to_string(kVersion));
  if (bytes.size() - header != size) throw ScriptError(what + " is truncated or corrupt (size mismatch)");
  const std::string payload = bytes.substr(header);
  if (fnv1a(payload.data(), payload.size()) != checksum)
    throw ScriptError(what + " is corrupt (checksum mismatch)");
  decode(payload, sim, what);
}

std::string write_periodic_restart(Simulation& sim, bool forces_current) {
  RestartSettings& restart = sim.restart;
  const std::string path = file_for_step(restart.file, sim.step);
  if (!restart.written.empty() && restart.written.back() == path) return path;
  write_restart_file(path, sim, forces_current);
  restart.written.push_back(path);
  while (restart.written.size() > 2) {
    std::error_code ignored;
    fs::remove(restart.written.front(), ignored);
    restart.written.erase(restart.written.begin());
  }
  return path;
}

std::string interrupt_message(Simulation& sim, int signal) {
  std::string message =
      std::string("interrupted by ") + signal_name(signal) + " at step " + std::to_string(sim.step);
  if (sim.restart.every > 0 && sim.domain.created) {
    try {
      message += "; final restart file " + write_periodic_restart(sim, sim.forces_current);
    } catch (const ScriptError& error) {
      message += "; the final restart file could not be written: " + std::string(error.what());
    }
  }
  return message;
}

void register_restart_commands(Interpreter& interpreter) {
  interpreter.add_command(
      "write_restart",
      [](Interpreter& in, Arguments& args) {
        const std::string file = args.word("restart file name");
        args.finish();
        in.require_unsafe("write_restart");
        Simulation& sim = in.simulation();
        sim.require_box("write_restart");
        std::string path = file;
        const auto star = path.find('*');
        if (star != std::string::npos) path.replace(star, 1, std::to_string(sim.step));
        write_restart_file(path, sim, sim.forces_current);
      },
      Interpreter::Effect::KeepsState);
  interpreter.add_command("read_restart", [](Interpreter& in, Arguments& args) {
    const std::string file = args.word("restart file name");
    args.finish();
    in.require_unsafe("read_restart");
    Simulation& sim = in.simulation();
    if (sim.domain.created || sim.particles.size() > 0)
      throw ScriptError("read_restart needs a script without a box (use clear first)");
    Simulation fresh;
    read_restart_file(file, fresh);  // into a fresh state: a failed read leaves nothing half done
    sim.domain = fresh.domain;
    sim.materials.resize(sim.domain.ntypes);
    sim.atom_style_set = fresh.atom_style_set;
    sim.step = fresh.step;
    sim.time = fresh.time;
    sim.dt = fresh.dt;
    sim.lost = fresh.lost;
    sim.last_sort_step = fresh.last_sort_step;
    sim.groups = fresh.groups;
    sim.particles = std::move(fresh.particles);
    sim.neighbors = std::move(fresh.neighbors);
    sim.pending_states = std::move(fresh.pending_states);
    sim.have_restored_forces = fresh.have_restored_forces;
    sim.restored_particles_hash = fresh.restored_particles_hash;
    in.output().print("Read restart file " + file + ": step " + std::to_string(sim.step) +
                      ", t = " + format_number("%.9g", sim.time) + " s, " +
                      std::to_string(sim.particles.size()) + " particles\n");
  });
  interpreter.add_command(
      "restart",
      [](Interpreter& in, Arguments& args) {
        RestartSettings& restart = in.simulation().restart;
        const long long every = args.integer_at_least("restart interval N (0: off)", 0);
        if (every == 0) {
          args.finish();
          restart = RestartSettings{};
          return;
        }
        const std::string file = args.word("restart file name");
        args.finish();
        in.require_unsafe("restart");
        if (file != restart.file) restart.written.clear();  // only files of this name rotate
        restart.every = every;
        restart.file = file;
      },
      Interpreter::Effect::KeepsState);
}

}  // namespace talus
