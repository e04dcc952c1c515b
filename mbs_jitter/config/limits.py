"""The literals, bounds and unit factors that more than one module checks or uses, defined once.

The floor of :mod:`mbs_jitter.config`: it imports nothing of the project and nothing but the
standard library, so every layer can import it, down to :mod:`mbs_jitter.pointing` and the
command modules at their top level (``mbs-jitter --help`` loads no numerical library). The
tables (pydantic ``Field`` bounds), the jobs' option checks (:func:`mbs_jitter.jobs._base.check_number`),
the command line's help texts and the library's own checks (the mirror loop's camera, the
pointing metrics' window conventions) read the values here; a literal's tuple is
``get_args`` of its ``Literal``, so the type and the runtime check cannot drift apart.

Units are in the names (SI, or the unit of the key the bound applies to: ``_DEG``, ``_MS``,
``_RPM``); a name without a unit is a count or a ratio. Each bound says what it bounds and why
that value; a value beyond a bound is taken for a typing error, not for a spacecraft.
"""

from __future__ import annotations

import math
from typing import Literal, get_args

__all__ = [
    "Convention", "CONVENTIONS", "DEFAULT_CONVENTION",
    "CameraModel", "CAMERA_MODELS", "DEFAULT_CAMERA_MODEL",
    "Fidelity", "FIDELITIES", "MULTIRATE_FIDELITY", "MIN_CARRIER_OVER_LOOP",
    "CampaignPlan", "CAMPAIGN_PLANS", "CampaignMetric", "CAMPAIGN_METRICS",
    "MIN_MU", "MAX_MU", "MIN_N_RED", "MAX_N_RED", "MAX_N_WINGS", "MAX_SADM_DURATION_S",
    "MAX_CASE_DURATION_S", "MAX_FSM_DELAY_MS", "MAX_FSM_FRAME_RATE_HZ", "MAX_CHECK_SAMPLES",
    "MAX_ANGLE_DEG", "MAX_MODE_FREQUENCY_HZ", "MAX_SOURCE_FREQUENCY_HZ", "MAX_GRID_ID",
    "MAX_LIST_ENTRIES", "MAX_HARMONICS", "MAX_MODES", "MAX_TOML_DEPTH", "MAX_SCENARIO_BYTES", "MAX_CSV_BYTES",
    "MAX_PSD_POINTS", "MAX_SCHEDULE_ENTRIES", "MAX_SAMPLES", "MAX_RESULT_BYTES", "MIN_BENCH_STEP_S",
    "MAX_BENCH_VALUE",
    "MIN_WINDOW_STEPS", "NAME_PATTERN", "NAME_CHARACTERS",
    "RPM_TO_RAD_S",
]

# ----------------------------------------------------------------------------- literals

#: window convention of the MPE/RPE (mbs_jitter.pointing): every placement and instant, centred,
#: trailing or disjoint windows
Convention = Literal["all", "centred", "trailing", "disjoint"]
#: the conventions, in the order the reports list them
CONVENTIONS: tuple[str, ...] = get_args(Convention)
#: the strict reading of a windowed requirement: every window placement and every instant in it
DEFAULT_CONVENTION: Convention = "all"

#: camera model of the mirror loop (mbs_jitter.fsm.loop): a realisable sampled camera, or the
#: paper's literal first-order low-pass at the frame rate
CameraModel = Literal["sampled", "paper-lowpass"]
#: the camera models
CAMERA_MODELS: tuple[str, ...] = get_args(CameraModel)
#: the camera that can be built (its loop cannot cross over above the frame rate's Nyquist frequency)
DEFAULT_CAMERA_MODEL: CameraModel = "sampled"

#: driver fidelity of the SADM simulation (mbs_jitter.sadm): switched H-bridges, their average, ideal currents,
#: and the averaged model stepped in exact multi-step blocks (the fast level, checked against the switched one)
Fidelity = Literal["switched", "averaged", "ideal", "averaged-multirate"]
#: the fidelities
FIDELITIES: tuple[str, ...] = get_args(Fidelity)
#: the fast fidelity: the averaged driver in exact blocks of fine steps, the mechanics at the block step
MULTIRATE_FIDELITY: Fidelity = "averaged-multirate"

#: sample plan of a campaign (mbs_jitter.campaign)
CampaignPlan = Literal["random", "lhs", "grid"]
#: the plans
CAMPAIGN_PLANS: tuple[str, ...] = get_args(CampaignPlan)
#: budget of each campaign sample: time domain, frequency-domain screen, or both
CampaignMetric = Literal["time", "fast", "both"]
#: the metrics
CAMPAIGN_METRICS: tuple[str, ...] = get_args(CampaignMetric)

# ----------------------------------------------------------------------------- the drive mechanism

#: least ratio of the PWM carrier frequency to the current loop's crossover kp / (2 pi L) [-] for the
#: "averaged-multirate" fidelity: below it the averaged bridge does not stand for the switched one
MIN_CARRIER_OVER_LOOP = 10.0
#: fewest micro-steps per full step [-]: 1 is full stepping
MIN_MU = 1
#: most micro-steps per full step [-]: the finest stepper drivers offer (1/256), four times the paper's
#: finest sweep point (64)
MAX_MU = 256
#: smallest gearbox reduction N_red [-]: 1 is a direct drive
MIN_N_RED = 1.0
#: largest gearbox reduction N_red [-]: hundreds of times the paper's 160 and 180, beyond any gear train
MAX_N_RED = 1.0e5
#: most motors one driver feeds [-]: the two wings, North and South
MAX_N_WINGS = 2
#: longest simulated run of the SADM on its rigid load [s]: 1e11 fine steps at the paper's 1e-5 s
MAX_SADM_DURATION_S = 1.0e6

# ----------------------------------------------------------------------------- budget, mirror, campaign

#: longest simulated record of a budget case, and any time in it (settling, switch-on) [s]: 100 times
#: the paper's 1000 s record, 5e8 structure steps at the default 2e-4 s
MAX_CASE_DURATION_S = 1.0e5
#: longest CCD delay of a mirror design [ms]. Not a frame: the sampled camera models a delay of any
#: number of frames (a delay line of tau * frame rate frames, 100 at 1000 frames/s), the paper-lowpass
#: camera a pure delay. The bound is the mirror's use: at 100 ms the sampled loop crosses over at
#: 0.6 Hz (10 frames/s) and 1.0 Hz (100 frames/s), far under the SADM lines the mirror is for (43 Hz
#: in the mirror case), and the paper-lowpass design's frequency grid grows with the delay (13 s of
#: design at 100 ms).
MAX_FSM_DELAY_MS = 100.0
#: highest camera frame rate of the mirror loop [frames/s, Hz]: a fine-guidance sensor runs 100 to 1000
#: (the paper's camera: 10)
MAX_FSM_FRAME_RATE_HZ = 1000.0
#: most samples of a campaign's fast metric run again in the time domain [-]: each is a whole budget
#: case; the check measures the screen's error, it is not a second campaign
MAX_CHECK_SAMPLES = 1000

# ----------------------------------------------------------------------------- scenario and sources

#: largest angle typed in degrees, either sign [deg] (tilts, rotations, gimbal angles, phases, a
#: slew): one turn
MAX_ANGLE_DEG = 360.0
#: highest cantilever (modal) frequency of an appendage in a scenario [Hz]: forty times the 2.5 kHz the
#: default structure step (2e-4 s) resolves, so the stiff modes of a finite-element model are kept
MAX_MODE_FREQUENCY_HZ = 1.0e5
#: highest frequency of a disturbance source [Hz] (a drive frequency and its harmonics, a PSD grid
#: point, a wheel's structural mode on its bearings): four times the 2.5 kHz the default structure
#: step resolves; not the modal bound (MAX_MODE_FREQUENCY_HZ), which bounds the structure, not its loads
MAX_SOURCE_FREQUENCY_HZ = 1.0e4
#: largest Nastran grid (and count) number [-]: an 8-digit integer field of the bulk data
MAX_GRID_ID = 99_999_999

# ----------------------------------------------------------------------------- sizes (checked before any work)

#: most entries of a list option or of a sweep list of a table (``--mu``, ``--n-red``, ``--delays-ms``,
#: ``--speeds-rpm``, ``[budget] mu`` and ``n_red``) [-]: every entry is at least one whole case (a
#: budget case simulates 1000 s); the paper's sweep has 7 micro-step ratios, and 64 is each power of
#: two to 256 at eight gearbox reductions, with room to spare
MAX_LIST_ENTRIES = 64
#: most harmonics of one series of a wheel model or of a harmonic source [-]: published wheel models
#: carry 5 to 30 harmonics (Masterson et al. 2002: 9 radial-force terms); each harmonic is a line of
#: the frequency-domain budget at every speed of a sweep
MAX_HARMONICS = 200
#: most cantilever modes typed in (``modal``) for one appendage [-]: a finite-element reduction
#: keeps tens to hundreds; each mode is two states of the linear model, whose eigen-analysis grows as
#: the cube of the states, so a few thousand is the most a budget can run with
MAX_MODES = 2000
#: deepest nesting of tables and arrays of a scenario file [-]: the deepest the schema reads is 6
#: (``appendages.<name>.modal.participation`` rows); far beyond, the validation would run out of stack
MAX_TOML_DEPTH = 32
#: fewest structure steps in the RPE window [-]: the RPE is a difference of the pointing over the
#: window, which needs two samples of it at least
MIN_WINDOW_STEPS = 2
#: largest scenario file read [bytes]: a scenario with thousands of typed-in modes is a few MB
MAX_SCENARIO_BYTES = 64 * 1024 ** 2
#: largest CSV file of a scenario's sources read [bytes]: a table of a few hundred rows is a few kB
MAX_CSV_BYTES = 64 * 1024 ** 2
#: most rows of a broadband source's PSD table (``freq_hz`` and ``psd``, typed in or read from its CSV
#: file) [-]: a measured spectrum on a logarithmic grid has a few hundred to a few thousand points
#: (1000 points per decade over four decades is 4000); every point is a line of the
#: frequency-domain budget at every speed of a sweep
MAX_PSD_POINTS = 10_000
#: most speed changes of the drive mechanism's ``[sadm] speed_schedule`` [-]: a mission's slews and
#: speed steps over a record are tens; each entry is a segment of the commanded profile the
#: simulation looks up at every fine step
MAX_SCHEDULE_ENTRIES = 1000
#: most samples of a campaign [-]: the campaign stores one file per sample and its statistics
#: read every one of them; a larger study is split into campaigns of other seeds
MAX_SAMPLES = 100_000
#: largest result read by the viewer's playback (``view --result``), the sum of its variables
#: decoded in memory [bytes]: a budget case of the longest record (1e5 s at the 100 Hz output,
#: 18 variables) is 1.4 GB; a file's variables are sized before any is read, so a small
#: compressed file cannot unpack to more than the memory holds
MAX_RESULT_BYTES = 4 * 1024 ** 3
#: smallest time step of identification data (``fsm-identify``) [s]: a 1 MHz sampler, ten times
#: the fastest mirror benches; below it the file's uniformity check (to 1e-6 of the step, and
#: 1e-12 s for the rounding of the written times) can no longer tell a missing sample
MIN_BENCH_STEP_S = 1.0e-6
#: largest magnitude of a value of identification data (time, input, output) or of a result's
#: variable played back, in the file's units [-]: the fit and the playback square and sum the
#: values, which must stay within a double (1.8e308)
MAX_BENCH_VALUE = 1.0e100
#: what an appendage or joint name may hold: it becomes the name of files and of the model's signals
NAME_PATTERN = r"[A-Za-z0-9_-]+"
#: the same, in words, for the messages
NAME_CHARACTERS = "letters, digits, '_' and '-'"

# ----------------------------------------------------------------------------- unit factors

#: 1 rpm in rad/s (wheel speeds are typed in rpm; every model turns them into rad/s)
RPM_TO_RAD_S = 2.0 * math.pi / 60.0
