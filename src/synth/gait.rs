//! Gait parameters, with the published data they come from.
//!
//! One gait cycle runs from the left heel's initial contact to its next one;
//! the right foot runs half a cycle behind. Phases are fractions of the cycle.
//!
//! ```text
//!  walk  left  |==stance (60%)==========|---swing (40%)---|
//!        right ------swing--|==stance==========|----------
//!              ^ double support 0–10%, 50–60%
//!  run   left  |==stance (35%)==|--------swing (65%)------|
//!        right ------|float|==stance==|float|-------------
//! ```

use super::SynthError;

/// The kind of motion to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Gait {
    /// Standing: breathing, a slow weight shift, relaxed arms.
    Idle,
    /// Walking, about 1.4 m/s by default.
    Walk,
    /// Running, about 3.5 m/s by default.
    Run,
    /// Standing as in idle, the right hand raised and waving (2 Hz): an
    /// upper-body gesture for an animation layer over locomotion.
    Wave,
}

impl Gait {
    /// The gait's default speed, in m/s.
    #[must_use]
    pub fn default_speed(self) -> f64 {
        match self {
            Gait::Idle | Gait::Wave => 0.0,
            Gait::Walk => WALK_SPEED,
            Gait::Run => RUN_SPEED,
        }
    }

    /// The cycles a clip holds unless asked otherwise: two strides of walk
    /// or run (so that each foot's stride appears whole twice), one idle loop.
    #[must_use]
    pub fn default_cycles(self) -> usize {
        match self {
            Gait::Idle | Gait::Wave => 1,
            Gait::Walk | Gait::Run => 2,
        }
    }

    /// The speeds this generator supports, in m/s.
    #[must_use]
    pub fn speed_range(self) -> (f64, f64) {
        match self {
            Gait::Idle | Gait::Wave => (0.0, 0.0),
            Gait::Walk => (0.6, 2.0),
            Gait::Run => (2.5, 5.0),
        }
    }
}

/// Free walking speed of adults: 1.37 m/s (82 m/min), Perry & Burnfield,
/// *Gait Analysis: Normal and Pathological Function* (2nd ed., 2010), ch. 4;
/// the generator's default rounds it to 1.4 m/s.
pub const WALK_SPEED: f64 = 1.4;
/// Adult cadence at free speed: 113 steps/min (Perry & Burnfield 2010).
pub const WALK_CADENCE: f64 = 113.0;
/// Adult stride length at free speed: 1.41 m (Perry & Burnfield 2010).
pub const WALK_STRIDE: f64 = 1.41;
/// The speed those walking figures were measured at.
pub const WALK_REFERENCE_SPEED: f64 = 1.37;
/// Default running speed, 3.5 m/s.
pub const RUN_SPEED: f64 = 3.5;
/// Preferred step frequency of recreational runners: 165 steps/min at
/// 3.04 m/s, and 3 steps/min more at a 15% higher speed (≈ 3.5 m/s):
/// van Oeveren et al., "Individual optimal step frequency during outdoor
/// running", *Eur. J. Sport Sci.* 20(2):182–190, 2020.
pub const RUN_CADENCE: f64 = 168.0;
/// The stride that cadence gives at 3.5 m/s: `2 · 60 · v / cadence` = 2.5 m.
pub const RUN_STRIDE: f64 = 2.0 * 60.0 * RUN_SPEED / RUN_CADENCE;

/// Everything the generator needs to know about one gait. Angles in
/// radians, lengths in metres, phases as fractions of the cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitParams {
    /// Which gait.
    pub gait: Gait,
    /// Forward speed of the root, m/s.
    pub speed: f64,
    /// Steps per minute (two steps per cycle); for idle, the loop's 60/period·2.
    pub cadence: f64,
    /// Fraction of the cycle each foot is on the ground.
    pub stance: f64,
    /// Phase (since heel strike) at which the forefoot lands: the end of
    /// the heel rocker.
    pub foot_flat: f64,
    /// Phase at which the heel rises: the start of the forefoot rocker.
    pub heel_off: f64,
    /// Foot pitch at initial contact, toes up.
    pub strike_pitch: f32,
    /// Foot pitch at toe-off, heel up (negative).
    pub toe_off_pitch: f32,
    /// Lateral distance between the two feet's lines of progression.
    pub step_width: f32,
    /// Each foot turned outwards from the direction of travel.
    pub toe_out: f32,
    /// How high the ankle lifts in swing above the path between the rockers.
    pub swing_lift: f32,
    /// The height of the quick lift just after toe-off that takes the toes
    /// off the floor before the foot travels forward.
    pub pickup: f32,
    /// Peak-to-peak vertical excursion of the pelvis.
    pub bob: f32,
    /// Lateral excursion of the pelvis each way, towards the stance leg.
    pub sway: f32,
    /// Pelvis rotation about the vertical, each way.
    pub pelvis_rotation: f32,
    /// Pelvic drop (obliquity) on the swing side, each way.
    pub pelvis_drop: f32,
    /// Forward tilt of the pelvis.
    pub pelvis_tilt: f32,
    /// Forward lean of the thorax.
    pub trunk_lean: f32,
    /// Thorax rotation against the pelvis, each way.
    pub thorax_rotation: f32,
    /// Shoulder flexion at the middle of the arm swing (negative: behind).
    pub arm_mean: f32,
    /// Shoulder flexion amplitude, each way.
    pub arm_swing: f32,
    /// Elbow flexion at the middle of the swing.
    pub elbow_mean: f32,
    /// Extra elbow flexion at the front of the swing.
    pub elbow_swing: f32,
    /// The longest the legs get, as a fraction of thigh + shank.
    pub max_reach: f32,
}

impl GaitParams {
    /// The parameters for `gait` at `speed` m/s (`None`: the gait's default).
    pub fn new(gait: Gait, speed: Option<f64>) -> Result<GaitParams, SynthError> {
        let speed = speed.unwrap_or(gait.default_speed());
        let (lo, hi) = gait.speed_range();
        if !(speed.is_finite() && speed >= lo && speed <= hi) {
            return Err(SynthError::Speed {
                gait,
                speed,
                lo,
                hi,
            });
        }
        Ok(match gait {
            Gait::Idle => GaitParams::idle(),
            Gait::Wave => GaitParams::wave(),
            Gait::Walk => GaitParams::walk(speed),
            Gait::Run => GaitParams::run(speed),
        })
    }

    /// Walking. Timing from Perry & Burnfield (2010): stance 60% of the
    /// cycle with double support 0–10% and 50–60%, heel rise at the start of
    /// terminal stance (~31–40%), foot flat after the loading response (~10%).
    /// Cadence and stride both scale with `√(v / 1.37)` from the free-speed
    /// means, so that their product is the speed (an assumption: people lengthen
    /// and quicken their steps together). Pelvis rotation ±4°, drop ±5° and a
    /// vertical excursion of about 4 cm, lateral ±2 cm, as Perry & Burnfield
    /// describe for free walking; arm swing about 35° in all with the elbow at
    /// ~20° (Murray, Sepic & Barnard 1967, "Patterns of sagittal rotation of
    /// the upper limbs in walking"). The swing lifts the ankle 1.8 cm over
    /// the path between the rockers, so that the toe tip, pointing down in
    /// mid-swing, clears the floor by about as much where it moves fastest:
    /// Winter's minimum toe clearance is 1.3 ± 0.5 cm ("Foot trajectory in
    /// human gait: a precise and multifactorial motor control task",
    /// *Phys. Ther.* 72:45–53, 1992).
    #[must_use]
    pub fn walk(speed: f64) -> GaitParams {
        let cadence = WALK_CADENCE * (speed / WALK_REFERENCE_SPEED).sqrt();
        GaitParams {
            gait: Gait::Walk,
            speed,
            cadence,
            stance: 0.60,
            foot_flat: 0.10,
            heel_off: 0.31,
            strike_pitch: 16f32.to_radians(),
            toe_off_pitch: -55f32.to_radians(),
            step_width: 0.10,
            toe_out: 6f32.to_radians(),
            swing_lift: 0.018,
            pickup: 0.05,
            bob: 0.04,
            sway: 0.02,
            pelvis_rotation: 4f32.to_radians(),
            pelvis_drop: 5f32.to_radians(),
            pelvis_tilt: 4f32.to_radians(),
            trunk_lean: 2f32.to_radians(),
            thorax_rotation: 4f32.to_radians(),
            arm_mean: -6f32.to_radians(),
            arm_swing: 17f32.to_radians(),
            elbow_mean: 20f32.to_radians(),
            elbow_swing: 8f32.to_radians(),
            max_reach: 0.998,
        }
    }

    /// Running. Step frequency from van Oeveren et al. (2020), 165 steps/min
    /// at 3.04 m/s rising 3 steps/min per 15% of speed. Novacheck, "The
    /// biomechanics of running", *Gait & Posture* 7:77–95, 1998: no double
    /// support but two float phases, toe-off at ~39% of the cycle at running
    /// speed and earlier as speed rises (35% here), knee flexion ~40° in
    /// stance and ~90° in swing (against ~20° and ~60° walking), more trunk
    /// lean, elbows held near 90°. The pelvis is lowest at mid-stance, with
    /// 6–8 cm of vertical oscillation.
    #[must_use]
    pub fn run(speed: f64) -> GaitParams {
        let cadence = 165.0 + 3.0 * (speed - 3.04) / (0.15 * 3.04);
        GaitParams {
            gait: Gait::Run,
            speed,
            cadence,
            stance: 0.34,
            foot_flat: 0.08,
            heel_off: 0.17,
            strike_pitch: 8f32.to_radians(),
            toe_off_pitch: -65f32.to_radians(),
            step_width: 0.06,
            toe_out: 5f32.to_radians(),
            swing_lift: 0.12,
            pickup: 0.09,
            bob: 0.06,
            sway: 0.01,
            pelvis_rotation: 6f32.to_radians(),
            pelvis_drop: 5f32.to_radians(),
            pelvis_tilt: 10f32.to_radians(),
            trunk_lean: 8f32.to_radians(),
            thorax_rotation: 8f32.to_radians(),
            arm_mean: -10f32.to_radians(),
            arm_swing: 30f32.to_radians(),
            elbow_mean: 85f32.to_radians(),
            elbow_swing: 15f32.to_radians(),
            max_reach: 0.99,
        }
    }

    /// Standing idle: an 8 s loop holding two breaths (15 breaths/min, inside
    /// the adult resting range of 12–20) and one slow side-to-side weight
    /// shift; quiet-standing sway is below 0.5 Hz (Winter, "Human balance and
    /// posture control during standing and walking", *Gait & Posture*
    /// 3:193–214, 1995). Arms hang with the elbows slightly bent.
    #[must_use]
    pub fn idle() -> GaitParams {
        GaitParams {
            gait: Gait::Idle,
            speed: 0.0,
            cadence: 2.0 * 60.0 / IDLE_PERIOD,
            stance: 1.0,
            foot_flat: 0.0,
            heel_off: 1.0,
            strike_pitch: 0.0,
            toe_off_pitch: 0.0,
            step_width: 0.22,
            toe_out: 8f32.to_radians(),
            swing_lift: 0.0,
            pickup: 0.0,
            bob: 0.006,
            sway: 0.03,
            pelvis_rotation: 2f32.to_radians(),
            pelvis_drop: 2.5f32.to_radians(),
            pelvis_tilt: 3f32.to_radians(),
            trunk_lean: 0.0,
            thorax_rotation: 1f32.to_radians(),
            arm_mean: -2f32.to_radians(),
            arm_swing: 2f32.to_radians(),
            elbow_mean: 12f32.to_radians(),
            elbow_swing: 2f32.to_radians(),
            max_reach: 0.998,
        }
    }

    /// Standing as in [`GaitParams::idle`] over a loop of [`WAVE_PERIOD`]
    /// (one breath), the right arm raised for [`WAVE_BEATS`] waves of the
    /// hand (2 Hz, a brisk greeting).
    #[must_use]
    pub fn wave() -> GaitParams {
        GaitParams {
            gait: Gait::Wave,
            cadence: 2.0 * 60.0 / WAVE_PERIOD,
            ..GaitParams::idle()
        }
    }

    /// Seconds per cycle before rounding to whole frames: two steps.
    #[must_use]
    pub fn nominal_period(&self) -> f64 {
        2.0 * 60.0 / self.cadence
    }
}

/// The frame rate clips are generated at unless asked otherwise.
pub const DEFAULT_FPS: f64 = 60.0;

/// The idle loop's length, in seconds.
pub const IDLE_PERIOD: f64 = 8.0;
/// Breaths per idle loop.
pub const IDLE_BREATHS: f64 = 2.0;

/// The wave loop's length, in seconds.
pub const WAVE_PERIOD: f64 = 4.0;
/// Waves of the hand per wave loop.
pub const WAVE_BEATS: f64 = 8.0;
