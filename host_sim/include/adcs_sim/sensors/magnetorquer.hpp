// Magnetorquers: the actuator command (common/include/adcs/messages.h) ->
// DRV8830 H-bridge output voltage steps -> coil currents -> magnetic dipole,
// torque m x B, and the coils' own magnetic field at points off their centres
// (for the magnetometer's coil bias and the HITL box's panel magnetometers).
// docs/models/sensors.md, "Magnetorquers".
//
// Driver (TI DRV8830 datasheet SLVSAB2G, sec. 7.3.2, table 1): the output
// voltage is set by the 6-bit VSET register, 0x06 .. 0x3F giving 0.48 .. 5.06 V
// in steps of 4 VREF / 64 = 80.3 mV (VREF = 1.285 V): V = 4 VREF VSET / 64,
// which reproduces every row of table 1 (the text's "(VSET + 1)" does not);
// VSET 0x00 .. 0x05 are reserved, so the smallest non-zero drive is 0.48 V.
// The bridge regulates the voltage across the coil; it cannot exceed the
// supply less the bridge's on-resistance drop: V_coil <= V_M R / (R + R_on).
// Direction is the sign (IN1/IN2). The coil is resistive: i = V / R (its
// inductive time constant L/R, ~1 ms for the air coils here, is neglected
// against 10-100 ms command periods).
//
// Dipole realisation (DIPOLE mode): the driver layer realises each coil's
// requested current i_k as a pulse inside the command's window [0, T),
// T = on_time_us: the smallest VSET step whose current I_k reaches |i_k| is
// switched on for t_k = T |i_k| / I_k (rounded to the driver's switching
// resolution, never beyond T) and then off, so the mean current over the
// window, I_k t_k / T, equals i_k to within I_k res / (2 T). This is how
// voltage-stepped drivers realise dipoles below their smallest step (0.48 V
// here); a request above the largest reachable current is the largest step
// for the whole window. DUTY mode stays literal (the step nearest to
// coil_duty x 5.06 V for the whole window).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <vector>

#include "adcs/messages.h"

namespace adcs::sim
{

constexpr double kMu0 = 1.25663706212e-6; // [T m/A] vacuum permeability (CODATA 2018)
constexpr double kDrv8830Vref_V = 1.285;  // [V] DRV8830 internal reference
constexpr int kDrv8830VsetMin = 0x06;     // smallest valid VSET (0.48 V)
constexpr int kDrv8830VsetMax = 0x3F;     // largest VSET (5.06 V)

// DRV8830 output voltage of a VSET code (0 for 0; 0x06..0x3F as table 1);
// throws std::invalid_argument for the reserved 1..5 or > 0x3F.
double drv8830_voltage(int vset);
// The VSET code whose voltage is nearest to |v_V| (0 below half the smallest
// step, 0x3F above 5.06 V).
int drv8830_vset_for(double v_V);

enum class CoilShape { circular, rectangular };

// One coil: a flat loop of `turns` turns.
struct CoilConfig {
    Eigen::Vector3d axis_B = Eigen::Vector3d::UnitX(); // [-] unit normal (dipole direction for +I)
    Eigen::Vector3d center_B_m = Eigen::Vector3d::Zero(); // [m] loop centre in the body frame
    CoilShape shape = CoilShape::rectangular;             // loop shape
    double radius_m = 0.04;                               // [m] circular: loop radius
    double side_a_m = 0.08; // [m] rectangular: side along side_a_dir_B
    double side_b_m = 0.08; // [m] rectangular: the other side
    Eigen::Vector3d side_a_dir_B =
        Eigen::Vector3d::UnitY(); // [-] rectangular: direction of side a (normal to axis)
    double turns = 200.0;         // [-]
    double resistance_ohm = 30.0; // [ohm] winding resistance
    double max_current_A = 0.25;  // [A] current limit (|i| clipped)
    // Area of one turn [m^2].
    double area_m2() const;
};

struct MagnetorquerConfig {
    std::array<CoilConfig, 3> coils;       // X, Y, Z coil (packet's coil_duty[0..2])
    double supply_V = 3.7;                 // [V] DRV8830 motor supply V_M (battery)
    double driver_on_resistance_ohm = 1.0; // [ohm] high + low side R_DS(on), DRV8830 typ.
    // [s] granularity of the per-coil on-times in DIPOLE mode (0: continuous).
    // A DRV8830 is switched over I2C (a VSET write is a 3-byte transaction,
    // ~70 us at 400 kHz); 1 ms is an assumed firmware timer tick.
    double pwm_resolution_s = 1e-3;
    // Three rectangular coils in the side panels of a 1.5U PyCubed (axes X, Y, Z),
    // 200 turns, 30 ohm: about 0.16 A m^2 per axis at 3.7 V (assumed figures;
    // docs/models/sensors.md).
    static MagnetorquerConfig pycubed_default();
};

// Validate (throws std::invalid_argument naming the field).
void validate(const MagnetorquerConfig &c);

// Which model of the coil's field at a point.
enum class CoilFieldModel {
    exact, // Biot-Savart of the finite loop (circular: elliptic integrals; rectangular: segments)
    dipole // point dipole m = N I A axis at the loop centre
};

// Field of one turn-set of a coil carrying current_A at point p_B_m [T]:
// exact (circular loop: Jackson 1999, eq. 5.37 in the closed form of Simpson
// et al. 2001, "Simple analytic expressions for the magnetic field of a
// circular current loop", NASA TM; rectangular: the finite straight wire
// B = mu0 I / (4 pi d) (cos a1 - cos a2) per side, Griffiths 1999, ex. 5.5)
// or the point dipole B = mu0 / (4 pi) (3 rhat (m . rhat) - m) / |r|^3.
// Throws std::invalid_argument at a point on the winding (exact) or at the
// centre (dipole).
Eigen::Vector3d coil_field_B_T(const CoilConfig &coil, double current_A,
                               const Eigen::Vector3d &p_B_m,
                               CoilFieldModel model = CoilFieldModel::exact);

// What the drivers do for one command.
struct CoilDrive {
    std::array<int, 3> vset{};      // [-] DRV8830 VSET code per coil (0 = off)
    std::array<int, 3> direction{}; // [-] +1, -1 or 0
    Eigen::Vector3d voltage_V =
        Eigen::Vector3d::Zero(); // [V] signed voltage across each coil while on
    Eigen::Vector3d current_A = Eigen::Vector3d::Zero(); // [A] signed coil current while on
    double on_time_s = 0.0; // [s] the command's window on_time_us (no coil is on after it)
    Eigen::Vector3d coil_on_time_s =
        Eigen::Vector3d::Zero(); // [s] per coil: on over [0, coil_on_time_s[k]), <= on_time_s
};

class Magnetorquers
{
  public:
    explicit Magnetorquers(const MagnetorquerConfig &config);
    // Latch a command (mode OFF, DIPOLE or DUTY; adcs_actuator_command_t).
    // DIPOLE: the coil currents i = M^-1 dipole_B_Am2 (M: column k = N_k A_k
    // axis_k), each realised as a pulse of the smallest sufficient DRV8830
    // step (after the supply and current limits) whose mean over on_time_us
    // is i_k (header comment); DUTY: coil_duty times the full 5.06 V, the
    // nearest step and the same limits, on for the whole on_time_us.
    // Non-finite command values, an unknown mode or |duty| > 1 throw
    // std::invalid_argument (the codec refuses them earlier).
    const CoilDrive &command(const adcs_actuator_command_t &cmd);
    void off();
    const CoilDrive &drive() const { return drive_; }
    // Coil currents and dipole t_s after the command (coil k on for
    // 0 <= t < coil_on_time_s[k]).
    Eigen::Vector3d current_A_at(double t_s) const;
    Eigen::Vector3d dipole_B_Am2_at(double t_s) const;
    // Dipole with every energised coil on (the steps' levels), and averaged
    // over [0, dt_s] or [t0_s, t1_s] after the command (sum over the coils of
    // M_k i_k |[t0, t1] n [0, t_k)| / (t1 - t0)); throws std::invalid_argument
    // unless t1 > t0.
    Eigen::Vector3d dipole_on_B_Am2() const;
    Eigen::Vector3d mean_dipole_B_Am2(double dt_s) const;
    Eigen::Vector3d mean_dipole_B_Am2(double t0_s, double t1_s) const;
    // The distinct times after the command at which a coil switches off,
    // ascending (between them the dipole is constant).
    std::vector<double> switch_times_s() const;
    // Torque m x B [N m] (b in tesla, body frame).
    static Eigen::Vector3d torque_B_N_m(const Eigen::Vector3d &dipole_B_Am2,
                                        const Eigen::Vector3d &b_B_T);
    // Field of all coils at currents_A at point p_B_m [T].
    Eigen::Vector3d field_B_T(const Eigen::Vector3d &currents_A, const Eigen::Vector3d &p_B_m,
                              CoilFieldModel model = CoilFieldModel::exact) const;
    // The 3 x 3 matrix K [nT/A] with field_nT = K currents at point p_B_m:
    // column k is the field of coil k at 1 A (the magnetometer's coil-bias
    // matrix of MagnetometerConfig).
    Eigen::Matrix3d field_matrix_nT_per_A(const Eigen::Vector3d &p_B_m,
                                          CoilFieldModel model = CoilFieldModel::exact) const;
    // The largest |dipole| each coil reaches [A m^2]: N A times the smaller of
    // the current limit and the supply-limited current (5.06 V or
    // V_M R / (R + R_on), whichever is lower, over R).
    Eigen::Vector3d max_dipole_Am2() const;
    // Dipole per ampere of each coil (column k = N_k A_k axis_k) [A m^2 / A].
    const Eigen::Matrix3d &dipole_per_amp() const { return m_per_a_; }
    const MagnetorquerConfig &config() const { return cfg_; }

  private:
    void set_voltage(int k, double v_signed);
    // Coil k's current at step vset after the supply and current limits [A], >= 0.
    double step_current_A(int k, int vset) const;
    // DIPOLE mode: realise the signed current i_A on coil k over a window of on_s.
    void realise_current(int k, double i_A, double on_s);
    MagnetorquerConfig cfg_;
    Eigen::Matrix3d m_per_a_;
    CoilDrive drive_;
};

} // namespace adcs::sim
