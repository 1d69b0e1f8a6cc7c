/// \brief `dump ID GROUP custom N FILE FIELD...`: the LAMMPS/LIGGGHTS text dump (ITEM:
/// TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS, ATOMS ...), readable by their tools and by OVITO.
#include <cstdio>
#include <fstream>
#include <functional>

#include "core/error.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "output/dump.h"
#include "particles/atom_variables.h"

namespace talus {

void Dump::maybe_write(const Simulation& sim) {
  if (!due(sim.step)) return;
  write(sim);
  last_written_ = sim.step;
}

std::string Dump::file_for_step(long long step) const {
  std::string name = file_;
  const auto star = name.find('*');
  if (star != std::string::npos) name.replace(star, 1, std::to_string(step));
  return name;
}

namespace {

/// One column of a custom dump: its name and how to read it.
struct Field {
  std::string name;
  bool integer;
  std::function<double(const ParticleStore&, std::size_t)> value;
  std::string variable = {};  ///< atom-style variable of a v_NAME field (value unused then)
};

Field make_field(const std::string& name) {
  using P = const ParticleStore&;
  auto vec = [](std::vector<Vec3> ParticleStore::*member, int d) {
    return [member, d](P p, std::size_t i) { return (p.*member)[i][d]; };
  };
  if (name == "id") return {name, true, [](P p, std::size_t i) { return static_cast<double>(p.id[i]); }};
  if (name == "type") return {name, true, [](P p, std::size_t i) { return static_cast<double>(p.type[i]); }};
  if (name == "radius") return {name, false, [](P p, std::size_t i) { return p.radius[i]; }};
  if (name == "diameter") return {name, false, [](P p, std::size_t i) { return 2.0 * p.radius[i]; }};
  if (name == "mass") return {name, false, [](P p, std::size_t i) { return p.mass[i]; }};
  if (name == "density") return {name, false, [](P p, std::size_t i) { return p.density[i]; }};
  static const char* vectors[][4] = {{"x", "y", "z", "x"},        {"vx", "vy", "vz", "v"},
                                     {"fx", "fy", "fz", "f"},     {"omegax", "omegay", "omegaz", "omega"},
                                     {"wx", "wy", "wz", "omega"}, {"tqx", "tqy", "tqz", "torque"}};
  for (const auto& row : vectors) {
    for (int d = 0; d < 3; ++d) {
      if (name != row[d]) continue;
      const std::string member = row[3];
      if (member == "x") return {name, false, vec(&ParticleStore::x, d)};
      if (member == "v") return {name, false, vec(&ParticleStore::v, d)};
      if (member == "f") return {name, false, vec(&ParticleStore::f, d)};
      if (member == "omega") return {name, false, vec(&ParticleStore::omega, d)};
      return {name, false, vec(&ParticleStore::torque, d)};
    }
  }
  static const std::vector<std::string> known{
      "id", "type", "radius", "diameter", "mass",   "density", "x",  "y",  "z",  "vx",  "vy",  "vz",
      "fx", "fy",   "fz",     "omegax",   "omegay", "omegaz",  "wx", "wy", "wz", "tqx", "tqy", "tqz"};
  throw ScriptError(unknown_name_message("dump custom field", name, known));
}

class DumpCustom : public Dump {
 public:
  explicit DumpCustom(DumpContext& c)
      : Dump(c.id, c.group, c.group_bit, c.every, c.file), in_(c.interpreter) {
    while (!c.args.done()) {
      const std::string name = c.args.word("field");
      if (name.rfind("v_", 0) == 0) {
        check_atom_variable(in_, name.substr(2));
        fields_.push_back({name, false, {}, name.substr(2)});
      } else {
        fields_.push_back(make_field(name));
      }
    }
    if (fields_.empty()) throw ScriptError("dump custom needs at least one field (e.g. id type x y z)");
  }

  bool modify(const std::string& keyword, Arguments& args) override {
    if (keyword == "precision") {
      precision_ = static_cast<int>(args.integer_at_least("precision (significant digits)", 1));
      if (precision_ > 17) throw ScriptError("precision must be at most 17");
      return true;
    }
    return false;
  }
  void close() override {
    if (stream_) stream_->flush();
    stream_.reset();
  }

 protected:
  void write(const Simulation& sim) override {
    // Atom-style variables first: one that fails leaves no half-written snapshot behind.
    std::vector<std::vector<double>> atom_values(fields_.size());
    for (std::size_t k = 0; k < fields_.size(); ++k)
      if (!fields_[k].variable.empty()) atom_values[k] = evaluate_atom_variable(in_, fields_[k].variable);
    const bool one_file_per_step = file().find('*') != std::string::npos;
    std::unique_ptr<std::ofstream> single;
    std::ofstream* out = nullptr;
    if (one_file_per_step) {
      single = std::make_unique<std::ofstream>(file_for_step(sim.step));
      out = single.get();
    } else {
      if (!stream_) stream_ = std::make_unique<std::ofstream>(file());
      out = stream_.get();
    }
    if (!*out) throw ScriptError("cannot open dump file '" + file_for_step(sim.step) + "'");
    const ParticleStore& p = sim.particles;
    std::size_t count = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.mask[i] & group_bit()) ++count;
    *out << "ITEM: TIMESTEP\n" << sim.step << "\nITEM: NUMBER OF ATOMS\n" << count << "\nITEM: BOX BOUNDS";
    for (int d = 0; d < 3; ++d) *out << (sim.domain.periodic[d] ? " pp" : " ff");
    *out << "\n";
    char buffer[128];
    for (int d = 0; d < 3; ++d) {
      std::snprintf(buffer, sizeof buffer, "%.*g %.*g\n", precision_, sim.domain.lo[d], precision_,
                    sim.domain.hi[d]);
      *out << buffer;
    }
    *out << "ITEM: ATOMS";
    for (const auto& field : fields_) *out << ' ' << field.name;
    *out << '\n';
    std::string line;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!(p.mask[i] & group_bit())) continue;
      line.clear();
      for (std::size_t k = 0; k < fields_.size(); ++k) {
        const double v = fields_[k].variable.empty() ? fields_[k].value(p, i) : atom_values[k][i];
        if (fields_[k].integer)
          std::snprintf(buffer, sizeof buffer, "%lld", static_cast<long long>(v));
        else
          std::snprintf(buffer, sizeof buffer, "%.*g", precision_, v);
        if (k > 0) line += ' ';
        line += buffer;
      }
      line += '\n';
      *out << line;
    }
    out->flush();
    if (!*out) throw ScriptError("writing dump file '" + file_for_step(sim.step) + "' failed");
  }

 private:
  Interpreter& in_;
  std::vector<Field> fields_;
  int precision_ = 10;
  std::unique_ptr<std::ofstream> stream_;
};

}  // namespace

std::unique_ptr<Dump> make_dump_vtk(DumpContext& context);

DumpRegistry make_dump_registry() {
  DumpRegistry registry("dump style");
  registry.add("vtk", make_dump_vtk);
  registry.add("custom",
               [](DumpContext& c) -> std::unique_ptr<Dump> { return std::make_unique<DumpCustom>(c); });
  return registry;
}

}  // namespace talus
