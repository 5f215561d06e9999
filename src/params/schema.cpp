// The parameter schema: every key gadfly reads, in one table, plus the cross-key checks.
//
// Names follow GADGET-4 where a key exists there (formats.md section 2.2); new keys get
// descriptive CamelCase names. Defaults follow DESIGN.md, numerics.md and formats.md. Whether a
// key may change on restart follows GADGET-4's PARAM_CHANGEABLE list. docs/parameters.md is
// generated from this table (test_params_doc fails if it drifts).
#include <algorithm>
#include <deque>
#include <string>
#include <unordered_map>

#include "gadfly/base/types.hpp"
#include "internal.hpp"

namespace gadfly::params {
namespace {

// Fluent builder so that each row of the table reads as one sentence.
class K {
 public:
  K(std::string_view name, ValueType type, Section section) {
    s_.name = name;
    s_.type = type;
    s_.section = section;
  }
  operator KeySpec() const { return s_; }  // NOLINT: implicit on purpose (table syntax)

  K& required() {
    s_.presence = Presence::Required;
    return *this;
  }
  // Optional: may stay unset (the getter then reports no value; is_set/has_value tell).
  K& optional() {
    s_.presence = Presence::Optional;
    return *this;
  }
  // Absent => the value of another key (same type), e.g. TimeOfFirstSnapshot <- TimeBegin.
  K& from(std::string_view key) {
    s_.presence = Presence::Optional;
    s_.default_from = key;
    return *this;
  }
  K& def(double v) {
    s_.presence = Presence::Defaulted;
    if (s_.type == ValueType::Double)
      s_.default_value = v;
    else
      s_.default_value = static_cast<long long>(v);
    return *this;
  }
  K& def_text(const char* v) {
    s_.presence = Presence::Defaulted;
    s_.default_value = std::string(v);
    return *this;
  }
  K& gt(double v) { return lower(v, false); }
  K& ge(double v) { return lower(v, true); }
  K& lt(double v) { return upper(v, false); }
  K& le(double v) { return upper(v, true); }
  K& one_of(std::vector<long long> v) {
    s_.allowed = std::move(v);
    return *this;
  }
  K& counts(std::vector<int> v) {
    s_.allowed_counts = std::move(v);
    return *this;
  }
  K& restart_ok() {
    s_.changeable_on_restart = true;
    return *this;
  }
  K& check(ValueCheck c) {
    s_.check = c;
    return *this;
  }
  K& doc(std::string_view d) {
    s_.doc = d;
    return *this;
  }

 private:
  K& lower(double v, bool inclusive) {
    s_.min = Bound{true, v, inclusive};
    return *this;
  }
  K& upper(double v, bool inclusive) {
    s_.max = Bound{true, v, inclusive};
    return *this;
  }
  KeySpec s_;
};

K integer(std::string_view n, Section s) {
  return K(n, ValueType::Int, s);
}
K flag(std::string_view n, Section s) {
  return K(n, ValueType::Bool, s);
}
K real(std::string_view n, Section s) {
  return K(n, ValueType::Double, s);
}
K text(std::string_view n, Section s) {
  return K(n, ValueType::String, s);
}
K reals(std::string_view n, Section s) {
  return K(n, ValueType::DoubleList, s);
}

// --- Extra validations with a specific message -------------------------------------------

std::string no_self_gravity(const Value& v) {
  if (std::get<long long>(v) == 1 && gadfly::kDim != 3)
    return "self-gravity needs a 3D build (GADFLY_DIM 3); this build is " +
           std::to_string(gadfly::kDim) + "D";
  return "";
}

std::string hdf5_only(const Value& v) {
  const long long f = std::get<long long>(v);
  if (f == 1 || f == 2)
    return "legacy GADGET binary formats 1 and 2 are not supported: expected 3 (HDF5); convert "
           "the file with GADGET-4 (restart flag 5) or a Python script";
  return "";
}

std::string plain_base_name(const Value& v) {
  const std::string& s = std::get<std::string>(v);
  // The base becomes <OutputDir>/<base>_NNN[.k].hdf5: a '.' would confuse readers that split
  // off the file number, a '/' would put snapshots outside OutputDir.
  if (s.find_first_of("./") != std::string::npos)
    return "the snapshot base name must not contain '.' or '/' (snapshots are written as "
           "OutputDir/<base>_NNN.hdf5; put directories in OutputDir)";
  return "";
}

using S = Section;

// GADGET-4's softening classes: a comoving length and a physical maximum for each, and the
// class of each particle type. KeySpec holds views: the generated names and docs live in `text`
// (a deque: its elements never move) for the program's lifetime.
void add_softening_keys(std::vector<KeySpec>& keys) {
  static std::deque<std::string> text;
  auto keep = [](std::string s) -> std::string_view { return text.emplace_back(std::move(s)); };
  for (int c = 0; c < kNumTypes; ++c) {
    const std::string n = std::to_string(c);
    keys.push_back(real(keep("SofteningComovingClass" + n), S::Gravity)
                       .def(0)
                       .ge(0)
                       .doc(keep("Plummer-equivalent softening length of softening class " + n +
                                 " (GADGET-4; spline support 2.8 times it; 0 = unsoftened)")));
  }
  for (int c = 0; c < kNumTypes; ++c) {
    const std::string n = std::to_string(c);
    keys.push_back(real(keep("SofteningMaxPhysClass" + n), S::Gravity)
                       .def(0)
                       .ge(0)
                       .doc(keep("comoving runs: the largest physical softening of class " + n +
                                 " (GADGET-4): the comoving length is min(SofteningComovingClass" +
                                 n + ", this / a); 0 = no maximum")));
  }
  for (int t = 0; t < kNumTypes; ++t) {
    const std::string n = std::to_string(t);
    keys.push_back(integer(keep("SofteningClassOfPartType" + n), S::Gravity)
                       .def(t)
                       .one_of({0, 1, 2, 3, 4, 5})
                       .doc(keep("softening class of particle type " + n +
                                 " (GADGET-4; default: class " + n + ")")));
  }
}

std::vector<KeySpec> build_schema() {
  std::vector<KeySpec> keys = {
      // Files
      text("InitCondFile", S::Files)
          .required()
          .doc("initial-conditions file (HDF5: with or without .hdf5)"),
      text("OutputDir", S::Files)
          .def_text("output")
          .restart_ok()
          .doc("directory for snapshots, logs and restart files (created, with its parents, when "
               "the run starts)"),
      text("SnapshotFileBase", S::Files)
          .def_text("snapshot")
          .restart_ok()
          .check(plain_base_name)
          .doc("snapshot base name: files are OutputDir/base_NNN.hdf5 (no '.' or '/')"),
      integer("ICFormat", S::Files)
          .def(3)
          .one_of({1, 2, 3})
          .restart_ok()
          .doc("format of the initial conditions (GADGET-4 meaning): 1 = GADGET binary (Fortran "
               "records), 2 = GADGET binary with 4-character block labels, 3 = HDF5 (GADGET or "
               "SWIFT flavour)"),
      integer("SnapFormat", S::Files)
          .def(3)
          .one_of({3})
          .restart_ok()
          .check(hdf5_only)
          .doc("format of snapshots: 3 = HDF5 (GADGET-4 profile)"),
      integer("NumFilesPerSnapshot", S::Files)
          .def(1)
          .ge(1)
          .restart_ok()
          .doc("files per snapshot (reduced to the number of ranks if larger)"),
      integer("MaxFilesWithConcurrentIO", S::Files)
          .def(0)
          .ge(0)
          .restart_ok()
          .doc("ranks reading or writing files at the same time (0 = all)"),

      // Output
      flag("OutputPotential", S::Output)
          .def(0)
          .restart_ok()
          .doc("1 = write the gravitational potential of every particle (dataset Potential; "
               "GADGET-4's OUTPUTPOTENTIAL as a parameter; needs SelfGravityOn 1)"),
      flag("OutputAcceleration", S::Output)
          .def(0)
          .restart_ok()
          .doc("1 = write the gravitational acceleration of every particle (dataset "
               "Acceleration; GADGET-4's OUTPUTACCELERATION as a parameter; needs "
               "SelfGravityOn 1)"),
      flag("OutputListOn", S::Output)
          .def(0)
          .restart_ok()
          .doc("1 = output times from OutputListFilename instead of "
               "TimeOfFirstSnapshot/TimeBetSnapshot"),
      text("OutputListFilename", S::Output)
          .def_text("")
          .restart_ok()
          .doc("file with one output time per line (used if OutputListOn = 1)"),
      real("TimeOfFirstSnapshot", S::Output)
          .from("TimeBegin")
          .restart_ok()
          .doc("time of the first snapshot (default: TimeBegin)"),
      real("TimeBetSnapshot", S::Output)
          .optional()
          .gt(0)
          .restart_ok()
          .doc("time between snapshots; required unless OutputListOn = 1"),
      real("TimeBetStatistics", S::Output)
          .from("TimeBetSnapshot")
          .gt(0)
          .restart_ok()
          .doc("time between entries of energy.txt (default: TimeBetSnapshot)"),

      // Time
      real("TimeBegin", S::Time).required().doc("time at the start of the simulation"),
      real("TimeMax", S::Time)
          .required()
          .doc("time at the end of the simulation (>= TimeBegin; may be increased on restart)"),
      real("CourantFac", S::Time)
          .def(0.15)
          .gt(0)
          .le(1)
          .restart_ok()
          .doc("Courant factor of the gas time step: SPH dt = C H / v_sig (GADGET-2), MFM dt = "
               "C dx / (v_sig / 2) with dx = V^(1/D) (GIZMO)"),
      real("MaxSizeTimestep", S::Time)
          .def(0.01)
          .gt(0)
          .restart_ok()
          .doc("largest allowed time step"),
      real("MinSizeTimestep", S::Time)
          .def(0)
          .ge(0)
          .restart_ok()
          .doc("stop the run if a particle needs a smaller step (0 = never)"),
      real("WakeUpFactor", S::Time)
          .def(4.1)
          .ge(0)
          .restart_ok()
          .doc("wake up an inactive neighbour when the pair signal speed exceeds this factor times "
               "its own (Saitoh & Makino 2009; GIZMO 4.1); 0 = time-step limiter off"),
      integer("TimeBinNeighbourMaxDelta", S::Time)
          .def(2)
          .ge(1)
          .restart_ok()
          .doc("neighbours stay within this many time bins of each other (SWIFT rule, with the "
               "limiter on)"),

      // Units
      real("UnitLength_in_cm", S::Units)
          .def(3.085678e21)
          .gt(0)
          .doc("internal length unit in cm (default 1 kpc)"),
      real("UnitMass_in_g", S::Units)
          .def(1.989e43)
          .gt(0)
          .doc("internal mass unit in g (default 1e10 solar masses)"),
      real("UnitVelocity_in_cm_per_s", S::Units)
          .def(1e5)
          .gt(0)
          .doc("internal velocity unit in cm/s (default 1 km/s); time unit = length/velocity"),

      // Hydro
      real("DesNumNgb", S::Hydro)
          .def(0)
          .ge(0)
          .restart_ok()
          .doc("desired effective number of neighbours in the kernel; 0 = the recommended number "
               "of the build's kernel, dimension and scheme (docs/build-switches.md)"),
      real("MaxNumNgbDeviation", S::Hydro)
          .def(0)
          .ge(0)
          .restart_ok()
          .doc("allowed deviation from DesNumNgb (0 = automatic: max(DesNumNgb/640, 0.05))"),
      real("MaxHsml", S::Hydro)
          .def(0)
          .ge(0)
          .restart_ok()
          .doc("largest smoothing length in internal length units (0 = unlimited)"),
      real("ArtBulkViscConst", S::Hydro)
          .def(1.0)
          .ge(0)
          .restart_ok()
          .doc("artificial viscosity alpha (SPH)"),
      integer("ViscositySwitch", S::Hydro)
          .def(1)
          .one_of({0, 1, 2})
          .restart_ok()
          .doc("SPH viscosity switch: 0 = constant ArtBulkViscConst, 1 = Balsara (1995) switch, "
               "2 = Cullen & Dehnen (2010) time-dependent alpha"),
      flag("ViscosityReconstruction", S::Hydro)
          .def(0)
          .restart_ok()
          .doc("SPH only: the viscosity sees the pair's velocity jump less what the two "
               "particles' least-squares velocity gradients explain (linear reconstruction to "
               "the midpoint with van Leer's limiter, after Rosswog 2015 and Frontiere et al. "
               "2017): none in a linear flow such as a homologous collapse, most of it in a "
               "shock. Off by default"),
      real("ViscosityAlphaMax", S::Hydro)
          .def(2.0)
          .gt(0)
          .restart_ok()
          .doc("largest viscosity alpha of the Cullen & Dehnen switch (GIZMO: 2)"),
      real("ViscosityAlphaMin", S::Hydro)
          .def(0.05)
          .ge(0)
          .restart_ok()
          .doc("floor of the Cullen & Dehnen viscosity alpha (GIZMO: 0.05)"),
      real("ViscosityDecayLength", S::Hydro)
          .def(0.05)
          .gt(0)
          .restart_ok()
          .doc("decay length l of the Cullen & Dehnen alpha: tau = H / (2 l v_sig) (GIZMO: 0.05)"),
      real("ArtCondConstant", S::Hydro)
          .def(0.25)
          .ge(0)
          .restart_ok()
          .doc("SPH artificial conduction coefficient alpha_u relative to the viscosity alpha "
               "(Price 2008 with GIZMO's pressure-jump signal speed; 0 = off)"),
      integer("MfmEntropicSwitch", S::Hydro)
          .def(1)
          .ge(0)
          .le(2)
          .restart_ok()
          .doc("MFM only: face-level entropic switch (numerics.md 4.11): 0 off, 1 GIZMO's "
               "(adiabatic energy flux on sub-sonic faces where the Riemann one would cool the "
               "colder side), 2 adiabatic on every sub-sonic face (docs/architecture.md)"),
      flag("EnergyEntropySwitch", S::Hydro)
          .def(0)
          .restart_ok()
          .doc("GIZMO's particle-level energy-entropy switch, SPH and MFM (numerics.md 4.11, off "
               "by default as in GIZMO): where 0.01 |g| dx exceeds max(u_old / 2, u_new) when a "
               "gas particle closes its step, u follows the adiabat u_old (rho / "
               "rho_old)^(gamma - 1) over the step instead of the energy equation; for cold, "
               "gravity-dominated flows, and cosmological gas (the Zel'dovich pancake needs it). "
               "Not conservative: the energy it changes is counted and logged (ENTROPY SWITCH "
               "lines)"),
      flag("MfmNeighbourControl", S::Hydro)
          .def(0)
          .restart_ok()
          .doc("MFM only: GIZMO's neighbour-number control (numerics.md 2.3): each particle's "
               "DesNumNgb and tolerance grow by up to 2x where its gradient matrix was poorly "
               "conditioned or its faces did not close (FCE > 0.35) in the last gradient loop. "
               "Off by default: no gain on the Sod tubes, L1(v) +49 % in the Toro 123 fans "
               "(docs/validation.md)"),
      integer("MfmSlopeLimiterTolerance", S::Hydro)
          .def(1)
          .ge(0)
          .le(3)
          .restart_ok()
          .doc("MFM only: the GIZMO cell limiter's variant (numerics.md 4.6.1): 0 conservative "
               "(2 alpha_lim), 1 default (d = max(H, r_max), no overshoot), 2 aggressive "
               "(d = H, alpha_lim / 2, overshoot 0.125), 3 GIZMO's pure-hydro form (d = H, "
               "overshoot 0.1)"),
      real("MfmDualEnergyEta", S::Hydro)
          .def(1e-3)
          .ge(0)
          .lt(1)
          .restart_ok()
          .doc("MFM only: dual-energy switch; where u < eta (u + v^2/2) after an exchange the "
               "primitive-rate update of u is used instead of the conserved one (Bryan et al. "
               "1995; 0 = off)"),
      real("GammaAdiabatic", S::Hydro)
          .def(5.0 / 3.0)
          .gt(1)
          .doc("adiabatic index gamma of the gas (default 5/3)"),
      real("InitGasTemp", S::Hydro)
          .def(0)
          .ge(0)
          .doc("initial gas temperature in K, given to the gas particles whose ICs have zero "
               "internal energy; mean molecular weight of a primordial gas (X = 0.76), fully "
               "ionised above 1e4 K, neutral below (GADGET-4); 0 = off"),
      real("MinEgySpec", S::Hydro)
          .def(0)
          .ge(0)
          .restart_ok()
          .doc("floor on the specific internal energy in internal units, applied at the end of "
               "every particle's step and counted in the log (0 = none)"),
      real("MinGasTemp", S::Hydro)
          .def(0)
          .ge(0)
          .restart_ok()
          .doc("floor on the gas temperature in K, as a specific energy for neutral primordial "
               "gas (GADGET-4); the floor is the larger of this and MinEgySpec (0 = none)"),

      // Gravity
      flag("SelfGravityOn", S::Gravity)
          .def(0)
          .check(no_self_gravity)
          .doc("1 = self-gravity of all particles: Barnes-Hut tree with quadrupoles, open "
               "boundaries (3D builds)"),
      real("GravityConstantInternal", S::Gravity)
          .def(0)
          .ge(0)
          .doc("G in internal units (GADGET-4); 0 = from the unit system and CODATA 2018"),
      integer("TypeOfOpeningCriterion", S::Gravity)
          .def(1)
          .one_of({0, 1})
          .restart_ok()
          .doc("tree opening: 0 = geometric (ErrTolTheta), 1 = GADGET's relative criterion "
               "(ErrTolForceAcc); the first force computation is always geometric"),
      real("ErrTolTheta", S::Gravity)
          .def(0.7)
          .gt(0)
          .restart_ok()
          .doc("opening angle of the geometric criterion l / r < theta (and of the first "
               "force computation)"),
      real("ErrTolForceAcc", S::Gravity)
          .def(0.0025)
          .gt(0)
          .restart_ok()
          .doc("relative criterion: a node is used if G M l^2 / r^4 <= alpha |a_old|"),
      integer("PMGRID", S::Gravity)
          .def(0)
          .ge(0)
          .le(1024)
          .doc("TreePM in a periodic cube: PM mesh points per side (GADGET-4's compile option); "
               "0 = tree with Ewald's correction"),
      real("ASMTH", S::Gravity)
          .def(1.25)
          .gt(0)
          .doc("TreePM split scale r_s in mesh cells (GADGET-4)"),
      real("RCUT", S::Gravity)
          .def(7.0)
          .gt(0)
          .doc("TreePM: short-range tree forces out to RCUT r_s (GADGET-4)"),
      real("MaxRMSDisplacementFac", S::Gravity)
          .def(0.25)
          .gt(0)
          .restart_ok()
          .doc("TreePM: the PM step moves each type's rms particle at most this fraction of "
               "min(mean spacing, r_s) (GADGET-2 rule, numerics.md 6.3)"),
      real("ErrTolIntAccuracy", S::Gravity)
          .def(0.025)
          .gt(0)
          .restart_ok()
          .doc("gravitational time step dt = sqrt(2 eta eps / |a|) (GADGET-4 eta)"),
  };
  add_softening_keys(keys);
  const std::vector<KeySpec> rest = {
      flag("AdaptiveGasSoftening", S::Gravity)
          .def(0)
          .doc("1 = gas softening follows the kernel: spline support max(H, 2.8 eps of the gas "
               "softening class) in gas-gas pairs, symmetrised, with the correction terms of "
               "Price & Monaghan (2007) that keep energy and momentum conserved (GIZMO's "
               "ADAPTIVE_GRAVSOFT_FORGAS; needs SelfGravityOn 1)"),

      // External fields (scene options; numerics.md 8.7, 8.9)
      reals("ExternalAcceleration", S::Gravity)
          .optional()
          .counts({3})
          .doc("constant external acceleration (three components), e.g. 0 -0.5 0 for "
               "Rayleigh-Taylor; unset = none"),
      integer("ExternalPotentialType", S::Gravity)
          .def(0)
          .one_of({0, 1, 2, 3})
          .doc("static external potential: 0 none, 1 point mass (Plummer-softened), 2 Hernquist "
               "(1990), 3 NFW"),
      reals("ExternalPotentialCentre", S::Gravity)
          .optional()
          .counts({3})
          .doc("centre of the external potential (unset = the origin)"),
      real("ExternalPotentialMass", S::Gravity)
          .def(0)
          .ge(0)
          .doc("mass of the external potential: the point mass, Hernquist M, or NFW M_200"),
      real("ExternalPotentialScaleRadius", S::Gravity)
          .def(0)
          .ge(0)
          .doc("Hernquist scale radius a or NFW r_s = r_200 / c"),
      real("ExternalPotentialConcentration", S::Gravity)
          .def(0)
          .ge(0)
          .doc("NFW concentration c = r_200 / r_s"),
      real("ExternalPotentialSoftening", S::Gravity)
          .def(0)
          .ge(0)
          .doc("Plummer softening of the external point mass"),

      // Frozen (boundary) particles
      integer("FrozenParticleType", S::Gravity)
          .def(-1)
          .one_of({-1, 0, 1, 2, 3, 4, 5})
          .doc("particles of this type are held fixed: they never move, keep zero velocity and "
               "still act as neighbours and sources (-1 = none)"),
      integer("FrozenParticleIDMin", S::Gravity)
          .def(0)
          .ge(0)
          .doc("particles with FrozenParticleIDMin <= ID <= FrozenParticleIDMax are held fixed "
               "(0 0 = none), e.g. the boundary layers of Rayleigh-Taylor"),
      integer("FrozenParticleIDMax", S::Gravity)
          .def(0)
          .ge(0)
          .doc("upper end (inclusive) of the frozen ID range"),

      // Cosmology
      flag("ICVelocitiesArePeculiar", S::Cosmology)
          .def(0)
          .doc("comoving runs: 1 = the ICs' velocities are peculiar velocities v_pec (GIZMO), "
               "0 = GADGET's v_pec / sqrt(a)"),
      flag("ComovingIntegrationOn", S::Cosmology)
          .def(0)
          .doc("1 = expanding background (numerics.md 7): TimeBegin, TimeMax and output times "
               "are scale factors, the timeline is uniform in ln a; gas with SPH or MFM in "
               "comoving form (numerics.md 7.3-7.4)"),
      real("Omega0", S::Cosmology)
          .def(0)
          .ge(0)
          .doc("matter density parameter at z = 0 (comoving runs only)"),
      real("OmegaLambda", S::Cosmology)
          .def(0)
          .ge(0)
          .doc("cosmological-constant density parameter at z = 0 (comoving runs only)"),
      real("OmegaBaryon", S::Cosmology)
          .def(0)
          .ge(0)
          .doc("baryon density parameter at z = 0 (comoving runs only)"),
      real("HubbleParam", S::Cosmology)
          .def(1.0)
          .gt(0)
          .doc("little h: H0 = 100 h km/s/Mpc; enters only the conversion to physical units"),

      // Domain
      reals("BoxSize", S::Domain)
          .optional()
          .counts({1, 3})
          .ge(0)
          .doc("periodic box: one side or three sides; 0 = open boundaries, as 0 in the IC "
               "header (GADGET-4 files of isolated runs carry it); unset = from the IC header"),
      real("TopNodeFactor", S::Domain)
          .def(32)
          .ge(1)
          .restart_ok()
          .doc("the top-level tree of the decomposition is refined until no leaf holds more than "
               "1/TopNodeFactor of one rank's share of particles or cost (at least TopNodeFactor "
               "leaves per rank)"),
      real("ActivePartFracForNewDomainDecomp", S::Domain)
          .def(0)
          .ge(0)
          .le(1)
          .restart_ok()
          .doc("test the balance (DomainImbalanceTolerance) and redo the decomposition only at "
               "sync points where at least this fraction of all particles is active (0 = at "
               "every sync point)"),
      real("TreeDomainUpdateFrequency", S::Domain)
          .def(0.1)
          .ge(0)
          .restart_ok()
          .doc("self-gravity (GADGET-2): the tree is rebuilt, and particles change rank, once "
               "the forces on the kept tree reach this fraction of all particles; in between "
               "its moments are recomputed from the drifted particles (0 = at every sync "
               "point; values other than 0 and the default need SelfGravityOn 1)"),
      real("DomainCountSlack", S::Domain)
          .def(0.1)
          .ge(0)
          .restart_ok()
          .doc("memory ceiling of the decomposition: no rank gets more than (1 + slack) x the "
               "mean particle count while the cost is balanced"),
      real("DomainImbalanceTolerance", S::Domain)
          .def(1.1)
          .ge(1)
          .restart_ok()
          .doc("redo the decomposition when max/mean work per rank exceeds this"),

      // RunControl
      real("TimeLimitCPU", S::RunControl)
          .def(1e9)
          .gt(0)
          .restart_ok()
          .doc("wall-clock limit of this job in s: at 85 % of it (GADGET-4) the run writes "
               "restart files at the end of the current step and stops with exit code 0 "
               "(resume with RestartFlag 1)"),
      real("CpuTimeBetRestartFile", S::RunControl)
          .def(3600)
          .ge(0)
          .restart_ok()
          .doc("wall-clock seconds between restart files written while the run goes on (0 = "
               "only at TimeLimitCPU and on a stop or restart file in OutputDir)"),
      real("FlushCpuTimeDiff", S::RunControl)
          .def(0)
          .ge(0)
          .restart_ok()
          .doc("least wall-clock seconds between flushes of the log files to disk (0 = after "
               "every line); they are always flushed when the run ends"),
      integer("MaxMemSize", S::RunControl)
          .def(0)
          .ge(0)
          .restart_ok()
          .doc("memory limit per rank in MB: the run stops with an error when a rank's peak "
               "resident memory exceeds it, checked after every step (0 = no limit)"),
  };
  keys.insert(keys.end(), rest.begin(), rest.end());
  return keys;
}

}  // namespace

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> table = build_schema();
  return table;
}

namespace detail {

std::size_t index_of(std::string_view name) {
  static const std::unordered_map<std::string_view, std::size_t> index = [] {
    std::unordered_map<std::string_view, std::size_t> m;
    for (std::size_t i = 0; i < schema().size(); ++i) m.emplace(schema()[i].name, i);
    return m;
  }();
  auto it = index.find(name);
  return it == index.end() ? schema().size() : it->second;
}

namespace {

// Read-only view of the values during cross-checks.
struct View {
  const ParameterSetBuilder& set;
  const Value& value(std::string_view key) const { return set.value(index_of(key)); }
  bool has(std::string_view key) const {
    return !std::holds_alternative<std::monostate>(value(key));
  }
  // Given in the file but with an error already reported: stay quiet about it.
  bool broken(std::string_view key) const { return line(key) > 0 && !has(key); }
  int line(std::string_view key) const { return set.line(index_of(key)); }
  double d(std::string_view key) const { return std::get<double>(value(key)); }
  long long i(std::string_view key) const { return std::get<long long>(value(key)); }
};

// "file:line" of a key, or just "file" when the key was defaulted.
std::string where(const std::string& file, int line) {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

}  // namespace

void cross_check(const ParameterSetBuilder& set, const std::string& file,
                 std::vector<std::string>& errors) {
  const View v{set};
  scheme_check(set, file, errors);
  pm_check(set, file, errors);
  cosmology_check(set, file, errors);

  if (v.has("TimeBegin") && v.has("TimeMax") && v.d("TimeMax") < v.d("TimeBegin")) {
    errors.push_back(
        where(file, v.line("TimeMax")) + ": key 'TimeMax' value '" + format_double(v.d("TimeMax")) +
        "' is smaller than TimeBegin = " + format_double(v.d("TimeBegin")) + " (line " +
        std::to_string(v.line("TimeBegin")) + "): expected TimeMax >= TimeBegin");
  }

  if (v.has("OutputListOn")) {
    const bool list = v.i("OutputListOn") == 1;
    if (!list && !v.has("TimeBetSnapshot") && !v.broken("TimeBetSnapshot")) {
      errors.push_back(file +
                       ": missing required key 'TimeBetSnapshot' (a floating-point number: time "
                       "between snapshots; required unless OutputListOn = 1)");
    } else if (list && !v.has("TimeBetStatistics") && !v.broken("TimeBetStatistics") &&
               !v.broken("TimeBetSnapshot")) {
      // TimeBetStatistics defaults to TimeBetSnapshot, which an output-list run may omit.
      errors.push_back(file +
                       ": missing required key 'TimeBetStatistics' (a floating-point number: "
                       "time between entries of energy.txt; needed when OutputListOn = 1 and "
                       "TimeBetSnapshot is not given)");
    }
    if (list && v.has("OutputListFilename") &&
        std::get<std::string>(v.value("OutputListFilename")).empty()) {
      errors.push_back(where(file, v.line("OutputListOn")) +
                       ": key 'OutputListOn' is 1 but OutputListFilename is not given: expected "
                       "the name of a file with one output time per line");
    }
  }

  if (v.has("BoxSize")) {
    const auto& sides = std::get<std::vector<double>>(v.value("BoxSize"));
    const bool any_zero = std::find(sides.begin(), sides.end(), 0.0) != sides.end();
    const bool all_zero = std::count(sides.begin(), sides.end(), 0.0) == long(sides.size());
    if (any_zero && !all_zero) {
      std::string text;
      for (double d : sides) text += (text.empty() ? "" : " ") + format_double(d);
      errors.push_back(where(file, v.line("BoxSize")) + ": key 'BoxSize' value '" + text +
                       "': expected every side > 0 (periodic) or 0 (open boundaries)");
    }
  }

  // Potential and acceleration exist only where gravity acts.
  const bool gravity = (v.has("SelfGravityOn") && v.i("SelfGravityOn") == 1) ||
                       v.has("ExternalAcceleration") ||
                       (v.has("ExternalPotentialType") && v.i("ExternalPotentialType") != 0);
  for (const char* key : {"OutputPotential", "OutputAcceleration"})
    if (v.has(key) && v.i(key) == 1 && !gravity)
      errors.push_back(where(file, v.line(key)) + ": key '" + key +
                       "' is 1 but nothing gravitates: expected SelfGravityOn 1 or an external "
                       "field");

  if (v.has("AdaptiveGasSoftening") && v.i("AdaptiveGasSoftening") == 1 &&
      !(v.has("SelfGravityOn") && v.i("SelfGravityOn") == 1))
    errors.push_back(where(file, v.line("AdaptiveGasSoftening")) +
                     ": key 'AdaptiveGasSoftening' is 1 but SelfGravityOn is 0: adaptive "
                     "softening acts on self-gravity only; expected SelfGravityOn 1");
  // Without a gravity tree the default (and 0) are inert; another value would act on nothing.
  const std::size_t k_tree = index_of("TreeDomainUpdateFrequency");
  if (v.has("TreeDomainUpdateFrequency") && v.line("TreeDomainUpdateFrequency") > 0 &&
      v.d("TreeDomainUpdateFrequency") != 0 &&
      set.value(k_tree) != schema()[k_tree].default_value &&
      !(v.has("SelfGravityOn") && v.i("SelfGravityOn") == 1))
    errors.push_back(where(file, v.line("TreeDomainUpdateFrequency")) +
                     ": key 'TreeDomainUpdateFrequency' is " +
                     format_double(v.d("TreeDomainUpdateFrequency")) +
                     " but SelfGravityOn is 0: it sets how often the gravity tree is rebuilt; "
                     "expected SelfGravityOn 1 or no such line");

  // Each external potential takes the keys it uses, with positive values, and no others.
  if (v.has("ExternalPotentialType")) {
    const long long type = v.i("ExternalPotentialType");
    static const char* const kNames[] = {"none", "point mass", "Hernquist", "NFW"};
    struct Use {
      const char* key;
      bool needed;  // required > 0 for this type (else: must not be given)
    };
    const Use uses[] = {{"ExternalPotentialMass", type >= 1},
                        {"ExternalPotentialScaleRadius", type == 2 || type == 3},
                        {"ExternalPotentialConcentration", type == 3},
                        {"ExternalPotentialSoftening", false}};
    for (const Use& u : uses) {
      if (!v.has(u.key)) continue;
      const bool given = v.line(u.key) > 0 && v.d(u.key) != 0;  // 0 is the default: inert
      if (u.needed && !(v.d(u.key) > 0))
        errors.push_back(where(file, v.line("ExternalPotentialType")) + ": ExternalPotentialType " +
                         std::to_string(type) + " (" + kNames[type] + ") needs " + u.key + " > 0");
      else if (!u.needed && given &&
               !(type == 1 && std::string(u.key) == "ExternalPotentialSoftening"))
        errors.push_back(where(file, v.line(u.key)) + ": key '" + u.key +
                         "' acts on nothing "
                         "with ExternalPotentialType " +
                         std::to_string(type) + " (" + kNames[type] + "): remove the line");
    }
    if (type == 0 && v.line("ExternalPotentialCentre") > 0)
      errors.push_back(where(file, v.line("ExternalPotentialCentre")) +
                       ": key 'ExternalPotentialCentre' acts on nothing with "
                       "ExternalPotentialType 0: remove the line");
  }

  if (v.has("FrozenParticleIDMin") && v.has("FrozenParticleIDMax") &&
      v.i("FrozenParticleIDMin") > v.i("FrozenParticleIDMax"))
    errors.push_back(where(file, v.line("FrozenParticleIDMin")) +
                     ": key 'FrozenParticleIDMin' is larger than FrozenParticleIDMax: expected "
                     "an inclusive range first <= last");

  if (v.has("MinSizeTimestep") && v.has("MaxSizeTimestep") &&
      v.d("MinSizeTimestep") > v.d("MaxSizeTimestep")) {
    errors.push_back(where(file, v.line("MinSizeTimestep")) + ": key 'MinSizeTimestep' value '" +
                     format_double(v.d("MinSizeTimestep")) +
                     "' is larger than MaxSizeTimestep = " + format_double(v.d("MaxSizeTimestep")) +
                     ": expected MinSizeTimestep <= MaxSizeTimestep");
  }
}

}  // namespace detail
}  // namespace gadfly::params
