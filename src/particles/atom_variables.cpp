#include "particles/atom_variables.h"

#include <functional>

#include "core/error.h"
#include "core/simulation.h"
#include "script/interpreter.h"

namespace talus {

void check_atom_variable(Interpreter& in, const std::string& name) {
  const Variable* variable = in.variables().find(name);
  if (variable == nullptr) throw ScriptError("no variable named '" + name + "' (v_" + name + ")");
  if (variable->style != Variable::Style::Atom)
    throw ScriptError("v_" + name + ": a per-particle field needs an atom-style variable (variable " + name +
                      " atom FORMULA)");
}

std::vector<double> evaluate_atom_variable(Interpreter& in, const std::string& name) {
  check_atom_variable(in, name);
  const std::string formula = in.variables().find(name)->values[0];
  Simulation& sim = in.simulation();
  struct Scope {  // the particle index is cleared however the loop ends
    Simulation& sim;
    ~Scope() { sim.evaluating_particle = -1; }
  } scope{sim};
  std::vector<double> values(sim.particles.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    sim.evaluating_particle = static_cast<long long>(i);
    values[i] = in.evaluator().evaluate(formula);
  }
  return values;
}

void register_atom_keywords(Interpreter& interpreter) {
  interpreter.on_clear([](Interpreter& in) {
    using Reader = std::function<double(const ParticleStore&, std::size_t)>;
    const std::vector<std::pair<std::string, Reader>> keywords{
        {"id", [](const ParticleStore& p, std::size_t i) { return static_cast<double>(p.id[i]); }},
        {"type", [](const ParticleStore& p, std::size_t i) { return static_cast<double>(p.type[i]); }},
        {"x", [](const ParticleStore& p, std::size_t i) { return p.x[i].x; }},
        {"y", [](const ParticleStore& p, std::size_t i) { return p.x[i].y; }},
        {"z", [](const ParticleStore& p, std::size_t i) { return p.x[i].z; }},
        {"vx", [](const ParticleStore& p, std::size_t i) { return p.v[i].x; }},
        {"vy", [](const ParticleStore& p, std::size_t i) { return p.v[i].y; }},
        {"vz", [](const ParticleStore& p, std::size_t i) { return p.v[i].z; }},
        {"fx", [](const ParticleStore& p, std::size_t i) { return p.f[i].x; }},
        {"fy", [](const ParticleStore& p, std::size_t i) { return p.f[i].y; }},
        {"fz", [](const ParticleStore& p, std::size_t i) { return p.f[i].z; }},
        {"omegax", [](const ParticleStore& p, std::size_t i) { return p.omega[i].x; }},
        {"omegay", [](const ParticleStore& p, std::size_t i) { return p.omega[i].y; }},
        {"omegaz", [](const ParticleStore& p, std::size_t i) { return p.omega[i].z; }},
        {"radius", [](const ParticleStore& p, std::size_t i) { return p.radius[i]; }},
        {"diameter", [](const ParticleStore& p, std::size_t i) { return 2.0 * p.radius[i]; }},
        {"mass", [](const ParticleStore& p, std::size_t i) { return p.mass[i]; }},
        {"density", [](const ParticleStore& p, std::size_t i) { return p.density[i]; }},
    };
    for (const auto& [name, read] : keywords) {
      in.evaluator().add_keyword(name, [&in, name = name, read = read] {
        const Simulation& sim = in.simulation();
        if (sim.evaluating_particle < 0 ||
            static_cast<std::size_t>(sim.evaluating_particle) >= sim.particles.size())
          throw ScriptError("'" + name + "' is a per-particle value: use it in an atom-style variable");
        return read(sim.particles, static_cast<std::size_t>(sim.evaluating_particle));
      });
    }
  });
}

}  // namespace talus
