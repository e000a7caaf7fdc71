// Record laws: how the paper's sine drag (t_half = C / PGV, alpha from eq. t12lettre)
// generalizes to a recorded ground motion. Each law maps a record to a mobility factor m_k
// per sample interval (physics/mobility.hpp: alpha(t) = alpha_0 / m_k, alpha_0 the drag of
// the record's equivalent sine, A = PGV^2 / PGA, w = PGA / PGV). Every law gives m_k = 1 for
// a sine sampled over whole periods, so the sine model is the special case (tested in
// tests/physics/test_record_laws.cpp against the sine scene, h(t) to the integrator's tolerance).
//
// The envelope window. Envelopes are taken over one dominant period T_p = 1 / f_p (f_p the
// record's predominant frequency, intensity.hpp) centred on t_k and shifted to lie inside the
// record at its ends (the whole record when it is shorter than T_p): window W_k of
// round(T_p / dt) intervals. Centred rather than trailing, since a trailing window lags the
// onset by up to a period (a sine's |a| starts at 0: a trailing envelope would call its first
// quarter period rigid), and a record is known in advance. Any window of length >= T/2
// holds a peak of a sine's |a| and |v|, so a sine's envelope is its peak everywhere.
//
// The laws (registry: record_laws(); `sink --record-law NAME`, default pgv-envelope):
//   pgv-envelope     the drag follows a running PGV:
//                      PGV_env(t_k) = max_{j in W_k} |v(t_j)|   (baseline-corrected v)
//                      t_half(t_k) = (C / PGV_env) (PGV_env / pgv_reference)^(1 - n),
//                      m_k = t_half(PGV) / t_half(PGV_env(t_k)) = (PGV_env(t_k) / PGV)^n;
//                    PGV_env = 0 (a silent stretch) is m_k = 0.
//   threshold-gated  the medium is fluid only while the acceleration envelope exceeds
//                    Gamma_HL g, rigid in between:
//                      A_env(t_k) = max_{j in W_k} |a(t_j)|,
//                      m_k = 1 if A_env(t_k) > Gamma_HL g, else 0;
//                    while fluid the drag is the record's: t_half = C / PGV.
// m_k is held over [t_k, t_k+1) (the value at the interval's first sample).
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "liquefy/motion/baseline.hpp"
#include "liquefy/motion/ground_motion.hpp"
#include "liquefy/physics/drag.hpp"
#include "liquefy/physics/mobility.hpp"

namespace liquefy::motion {

// What a law may use besides the record.
struct RecordLawInputs {
  double gamma_hl = 0.0;  // 1, the scene's Gamma_HL (rigid | H.L.)
  physics::DragLaw drag;  // n = pgv_exponent, C, pgv_reference
};

struct RecordLawInfo {
  std::string_view name;
  std::string_view equation;  // one line, for --help, reports and the README
  physics::Mobility (*mobility)(const GroundMotion& m, const CorrectedMotion& c, const RecordLawInputs& in);
  // The mobility depends on the drag's PGV exponent n (so a fit of n under this law would
  // have to move the mobility with it: fit refuses --fit-exponent on record runs then).
  bool uses_exponent = false;
};

inline constexpr std::string_view default_record_law = "pgv-envelope";
std::span<const RecordLawInfo> record_laws();
const RecordLawInfo* find_record_law(std::string_view name);
// "pgv-envelope | threshold-gated": the one list messages quote.
std::string record_law_choices();

// The envelope window in intervals, round(T_p / dt) with T_p = 1 / f_p, at least 1 and at
// most the record's intervals; and the window's first sample for sample k (see above).
std::size_t envelope_window(const GroundMotion& m);
// max |x_j| over W_k for every sample k (x sampled on m's grid).
std::vector<double> running_envelope(const std::vector<double>& x, std::size_t window);

// The law `name` on the record (throws ConfigError keyed "record_law" for an unknown name).
physics::Mobility record_mobility(std::string_view name, const GroundMotion& m, const RecordLawInputs& in);

}  // namespace liquefy::motion
