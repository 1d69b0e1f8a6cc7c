/// \brief Commands that set up the box and the particles: atom_style, boundary, create_box,
/// delete_particles (delete_atoms), group, set, and the LIGGGHTS settings that mean nothing in
/// one shared-memory process (atom_modify, newton, communicate, hard_particles).
#include "particles/particle_commands.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "particles/atom_variables.h"
#include "script/interpreter.h"

namespace talus {
namespace {

const Region& find_region(const Simulation& sim, const std::string& id) {
  const auto it = sim.regions.find(id);
  if (it == sim.regions.end()) throw ScriptError("region '" + id + "' does not exist");
  return *it->second;
}

void atom_style(Interpreter& in, Arguments& args) {
  const std::string style = args.word("atom style");
  if (style != "sphere" && style != "granular")
    throw ScriptError("atom style '" + style +
                      "' is not supported; Talus particles are spheres (atom_style sphere or granular)");
  args.finish();
  in.simulation().atom_style_set = true;
}

void boundary(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  if (sim.domain.created) throw ScriptError("boundary must come before create_box or read_data");
  for (int d = 0; d < 3; ++d) {
    const std::string flag = args.word(std::string("boundary flag for ") + char('x' + d));
    if (flag == "p")
      sim.domain.periodic[d] = true;
    else if (flag == "f" || flag == "ff")
      sim.domain.periodic[d] = false;
    else
      throw ScriptError(std::string("boundary flag for ") + char('x' + d) +
                        " must be p (periodic) or f (fixed), got '" + flag + "'");
  }
  args.finish();
}

void create_box(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  if (sim.domain.created) throw ScriptError("the box already exists");
  const int ntypes = static_cast<int>(args.integer_at_least("number of particle types", 1));
  if (ntypes > 64) throw ScriptError("at most 64 particle types, got " + std::to_string(ntypes));
  const std::string region_id = args.word("region ID");
  args.finish();
  const Bounds b = find_region(sim, region_id).bounds();
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(b.lo[d]) || !std::isfinite(b.hi[d]))
      throw ScriptError("create_box needs a finite region (a block without INF), and '" + region_id +
                        "' is not");
  set_box(sim, b.lo, b.hi, ntypes);
}

void delete_particles(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  const std::string style = args.keyword("delete style", {"region", "group"});
  const std::string id = args.word(style + " ID");
  while (!args.done()) {  // LIGGGHTS/LAMMPS keywords that change nothing here
    const std::string keyword = args.keyword("delete keyword", {"compress", "mol"});
    args.yes_no(keyword);
  }
  ParticleStore& p = sim.particles;
  std::vector<bool> doomed(p.size(), false);
  if (style == "region") {
    const Region& region = find_region(sim, id);
    for (std::size_t i = 0; i < p.size(); ++i) doomed[i] = region.contains(p.x[i]);
  } else {
    const unsigned bit = sim.groups.bit(id);
    for (std::size_t i = 0; i < p.size(); ++i) doomed[i] = (p.mask[i] & bit) != 0;
  }
  const auto count = std::count(doomed.begin(), doomed.end(), true);
  p.remove_if(doomed);
  in.output().print("Deleted " + std::to_string(count) + " particles, " + std::to_string(p.size()) +
                    " remain\n");
}

/// `group ID type T...|region R|id I...|union G...|subtract G...|intersect G...|delete|clear`
void group(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  ParticleStore& p = sim.particles;
  const std::string id = args.word("group ID");
  const std::string style = args.keyword(
      "group style", {"type", "region", "id", "union", "subtract", "intersect", "delete", "clear"});
  if (style == "delete") {
    args.finish();
    const unsigned bit = sim.groups.bit(id);
    for (const auto& fix : sim.fixes)
      if (fix->group() == id)
        throw ScriptError("group '" + id + "' is used by fix " + fix->id() + "; unfix it first");
    for (const auto& compute : sim.computes)
      if (compute->group() == id)
        throw ScriptError("group '" + id + "' is used by compute " + compute->id() + "; uncompute it first");
    for (auto& mask : p.mask) mask &= ~bit;
    sim.groups.remove(id);
    return;
  }
  if (id == "all") throw ScriptError("group 'all' cannot be changed");
  const unsigned bit = sim.groups.find_or_create(id);
  if (style == "clear") {
    args.finish();
    for (auto& mask : p.mask) mask &= ~bit;
    return;
  }
  std::vector<bool> member(p.size(), false);
  if (style == "type" || style == "id") {
    if (args.done()) throw ScriptError("group " + style + " needs at least one value or range");
    const long long hi = style == "type" ? sim.domain.ntypes : p.max_id();
    for (const auto& word : args.rest()) {
      const auto [first, last] = parse_range(word, 1, hi, "group " + style);
      for (std::size_t i = 0; i < p.size(); ++i) {
        const long long value = style == "type" ? p.type[i] : p.id[i];
        if (value >= first && value <= last) member[i] = true;
      }
    }
  } else if (style == "region") {
    const Region& region = find_region(sim, args.word("region ID"));
    args.finish();
    for (std::size_t i = 0; i < p.size(); ++i) member[i] = region.contains(p.x[i]);
  } else {
    const std::vector<std::string> others = args.rest();
    if (others.empty() || (style == "subtract" && others.size() < 2))
      throw ScriptError("group " + style + " needs " +
                        (style == "subtract" ? "at least two groups" : "at least one group"));
    std::vector<unsigned> bits;
    for (const auto& other : others) bits.push_back(sim.groups.bit(other));
    for (std::size_t i = 0; i < p.size(); ++i) {
      const unsigned m = p.mask[i];
      if (style == "union") {
        for (unsigned b : bits) member[i] = member[i] || (m & b);
      } else if (style == "intersect") {
        bool all = true;
        for (unsigned b : bits) all = all && (m & b);
        member[i] = all;
      } else {
        bool rest = false;
        for (std::size_t k = 1; k < bits.size(); ++k) rest = rest || (m & bits[k]);
        member[i] = (m & bits[0]) && !rest;
      }
    }
  }
  long long count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (member[i]) p.mask[i] |= bit;
    if (p.mask[i] & bit) ++count;
  }
  in.output().print(std::to_string(count) + " particles in group " + id + "\n");
}

/// `set group|type|atom ID KEYWORD VALUE ...` with diameter, density, type, vx, vy, vz, omega.
void set(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  ParticleStore& p = sim.particles;
  const std::string style = args.keyword("set style", {"group", "type", "atom"});
  const std::string target = args.word(style + " ID");
  std::vector<bool> chosen(p.size(), false);
  if (style == "group") {
    const unsigned bit = sim.groups.bit(target);
    for (std::size_t i = 0; i < p.size(); ++i) chosen[i] = (p.mask[i] & bit) != 0;
  } else {
    const long long hi = style == "type" ? sim.domain.ntypes : p.max_id();
    const auto [first, last] = parse_range(target, 1, hi, "set " + style);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const long long value = style == "type" ? p.type[i] : p.id[i];
      chosen[i] = value >= first && value <= last;
    }
  }
  if (args.done()) throw ScriptError("set needs at least one KEYWORD VALUE");
  while (!args.done()) {
    const std::string keyword =
        args.keyword("set keyword", {"diameter", "density", "type", "vx", "vy", "vz", "omega"});
    if (keyword == "omega") {
      const Vec3 w{args.number("omega x"), args.number("omega y"), args.number("omega z")};
      for (std::size_t i = 0; i < p.size(); ++i)
        if (chosen[i]) p.omega[i] = w;
      continue;
    }
    if (keyword == "type") {
      const long long t = args.integer_at_least("type", 1);
      if (t > sim.domain.ntypes) throw ScriptError("type " + std::to_string(t) + " is out of range");
      for (std::size_t i = 0; i < p.size(); ++i)
        if (chosen[i]) p.type[i] = static_cast<int>(t);
      continue;
    }
    const double value =
        keyword == "diameter" || keyword == "density" ? args.positive(keyword) : args.number(keyword);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!chosen[i]) continue;
      if (keyword == "diameter") {
        p.radius[i] = 0.5 * value;
        p.update_mass(i);
      } else if (keyword == "density") {
        p.density[i] = value;
        p.update_mass(i);
      } else {
        p.v[i][keyword[1] - 'x'] = value;
      }
    }
  }
}

/// Accepts a LIGGGHTS/LAMMPS setting that has no meaning in one shared-memory process.
void accept_setting(Interpreter&, Arguments& args) {
  if (args.done()) throw ScriptError("missing argument: setting value");
  args.rest();
}

}  // namespace

void set_box(Simulation& sim, const Vec3& lo, const Vec3& hi, int ntypes) {
  for (int d = 0; d < 3; ++d)
    if (!(hi[d] > lo[d])) throw ScriptError("the box must have positive length in every direction");
  sim.domain.lo = lo;
  sim.domain.hi = hi;
  sim.domain.ntypes = ntypes;
  sim.domain.created = true;
  sim.materials.resize(ntypes);
}

void register_particle_commands(Interpreter& interpreter) {
  interpreter.add_command("atom_style", atom_style);
  interpreter.add_command("boundary", boundary);
  interpreter.add_command("create_box", create_box);
  interpreter.add_command("delete_particles", delete_particles);
  interpreter.add_command("delete_atoms", delete_particles);
  interpreter.add_command("group", group);
  interpreter.add_command("set", set);
  for (const char* name : {"atom_modify", "newton", "communicate", "hard_particles", "processors"})
    interpreter.add_command(name, accept_setting, Interpreter::Effect::KeepsState);
  register_data_commands(interpreter);
  register_group_functions(interpreter);
  register_atom_keywords(interpreter);
}

}  // namespace talus
