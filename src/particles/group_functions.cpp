/// \brief Group functions of equal-style expressions, as in LAMMPS: count(g), mass(g),
/// xcm(g,dim), vcm(g,dim) (mass-weighted centre and velocity) and bound(g,xmin|xmax|...).
#include <algorithm>
#include <limits>

#include "core/error.h"
#include "core/simulation.h"
#include "particles/particle_commands.h"
#include "script/interpreter.h"

namespace talus {
namespace {

int dimension(const std::string& word) {
  if (word == "x") return 0;
  if (word == "y") return 1;
  if (word == "z") return 2;
  throw ScriptError("dimension must be x, y or z, got '" + word + "'");
}

}  // namespace

void register_group_functions(Interpreter& interpreter) {
  interpreter.on_clear([](Interpreter& in) {
    Evaluator& evaluator = in.evaluator();
    evaluator.add_function("count", {1, 1, [&in](Evaluator&, const std::vector<std::string>& a) {
                                       const Simulation& sim = in.simulation();
                                       const unsigned bit = sim.groups.bit(a[0]);
                                       return static_cast<double>(
                                           std::count_if(sim.particles.mask.begin(), sim.particles.mask.end(),
                                                         [bit](unsigned m) { return (m & bit) != 0; }));
                                     }});
    evaluator.add_function("mass", {1, 1, [&in](Evaluator&, const std::vector<std::string>& a) {
                                      const Simulation& sim = in.simulation();
                                      const unsigned bit = sim.groups.bit(a[0]);
                                      double total = 0.0;
                                      for (std::size_t i = 0; i < sim.particles.size(); ++i)
                                        if (sim.particles.mask[i] & bit) total += sim.particles.mass[i];
                                      return total;
                                    }});
    for (const char* name : {"xcm", "vcm"}) {
      const bool position = name[0] == 'x';
      evaluator.add_function(
          name, {2, 2, [&in, position, name](Evaluator&, const std::vector<std::string>& a) {
                   const Simulation& sim = in.simulation();
                   const unsigned bit = sim.groups.bit(a[0]);
                   const int d = dimension(a[1]);
                   double total = 0.0, weighted = 0.0;
                   for (std::size_t i = 0; i < sim.particles.size(); ++i) {
                     if (!(sim.particles.mask[i] & bit)) continue;
                     total += sim.particles.mass[i];
                     weighted +=
                         sim.particles.mass[i] * (position ? sim.particles.x[i][d] : sim.particles.v[i][d]);
                   }
                   if (total == 0.0)
                     throw ScriptError(std::string(name) + "(" + a[0] + "): the group is empty");
                   return weighted / total;
                 }});
    }
    evaluator.add_function(
        "bound",
        {2, 2, [&in](Evaluator&, const std::vector<std::string>& a) {
           const Simulation& sim = in.simulation();
           const unsigned bit = sim.groups.bit(a[0]);
           const std::string& which = a[1];
           if (which.size() != 4 || (which.substr(1) != "min" && which.substr(1) != "max") ||
               (which[0] != 'x' && which[0] != 'y' && which[0] != 'z'))
             throw ScriptError("bound() takes xmin, xmax, ymin, ymax, zmin or zmax, got '" + which + "'");
           const int d = dimension(which.substr(0, 1));
           const bool lower = which.substr(1) == "min";
           double value =
               lower ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
           bool any = false;
           for (std::size_t i = 0; i < sim.particles.size(); ++i) {
             if (!(sim.particles.mask[i] & bit)) continue;
             any = true;
             const double x = sim.particles.x[i][d];
             value = lower ? std::min(value, x) : std::max(value, x);
           }
           if (!any) throw ScriptError("bound(" + a[0] + "): the group is empty");
           return value;
         }});
  });
}

}  // namespace talus
