"""The fast steering mirror: model, optical loop, identification and PI design.

Stable entry points: :func:`correct_line_of_sight` (the one mirror-on-line-of-sight function,
with ``frame_rate_hz``, ``camera_model`` and ``exposure_fraction``), :func:`synthesize_pi_per_delay`
(same camera keywords), :func:`synthesize_pi`, :func:`loop_margins`, :func:`line_rejection`,
:class:`CcdParameters`, :data:`CAMERA_MODELS`, :data:`DEFAULT_CAMERA_MODEL`,
:data:`DEFAULT_FRAME_RATE_HZ`; :func:`mbs_jitter.fsm.plots.fig17_figure` for the paper's Fig. 17.

Modules
-------
model
    Eq. (15) per axis, theoretical (Eq. 16) and identified (Eq. 17) parameters.
loop
    The optical loop of Fig. 16, the two camera models (``"sampled"``, the default: exposure,
    frames, delay and the PI at the frame rate; ``"paper-lowpass"``: the paper's literal
    first-order low-pass and pure delay) and the simulation on a line-of-sight history.
sampled
    The sampled camera's loop as an exact discrete-time system at the frame rate.
design
    Exact margins (continuous with the exact delay, or discrete on the unit circle), PI
    synthesis per camera delay, time-domain margin check, rejection of jitter lines.
ident
    SRIVC continuous-time estimation, estimation from frequency responses.
correction
    The mirror loop applied to a line of sight, with the one switch-on policy.
bench
    The simulated identification bench and (time, input, output) CSV files.
plots
    Bode and Nichols plots of a design, Fig. 17 (matplotlib, imported lazily).
report
    The figure files of ``fsm --plot DIR`` (through :mod:`mbs_io`).
"""

from mbs_jitter.fsm.bench import CsvFormatError, IoData, read_io_csv, simulate_bench, write_io_csv
from mbs_jitter.fsm.correction import (
    LOOP_SETTLE_S,
    FsmCorrection,
    SwitchOnError,
    check_switch_on,
    correct_line_of_sight,
    switch_on_range_s,
)
from mbs_jitter.fsm.design import (
    DesignRequirements,
    LoopMargins,
    PiDesign,
    check_margins_time_domain,
    line_rejection,
    loop_margins,
    open_loop_frequency_response,
    synthesize_pi,
    synthesize_pi_per_delay,
)
from mbs_jitter.fsm.ident import (
    FsmParameterEstimate,
    IdentificationError,
    TfEstimate,
    fsm_parameters_from_estimate,
    srivc,
    tf_from_frequency_response,
)
from mbs_jitter.fsm.loop import (
    CAMERA_MODELS,
    DEFAULT_CAMERA_MODEL,
    DEFAULT_FRAME_RATE_HZ,
    MAX_FSM_FRAME_RATE_HZ,
    CcdParameters,
    FsmLoop,
    FsmLoopResult,
    PiGains,
    open_loop_response,
    simulate_fsm_loop,
)
from mbs_jitter.fsm.model import (
    FsmParameterError,
    FsmParameters,
    fsm_state_space,
    fsm_transfer_function,
    identified_parameters,
    theoretical_parameters,
)

__all__ = [
    "CAMERA_MODELS",
    "DEFAULT_CAMERA_MODEL",
    "DEFAULT_FRAME_RATE_HZ",
    "MAX_FSM_FRAME_RATE_HZ",
    "LOOP_SETTLE_S",
    "CcdParameters",
    "CsvFormatError",
    "DesignRequirements",
    "FsmCorrection",
    "FsmLoop",
    "FsmLoopResult",
    "FsmParameterError",
    "FsmParameterEstimate",
    "FsmParameters",
    "IdentificationError",
    "IoData",
    "LoopMargins",
    "PiDesign",
    "PiGains",
    "TfEstimate",
    "SwitchOnError",
    "check_margins_time_domain",
    "check_switch_on",
    "correct_line_of_sight",
    "fsm_parameters_from_estimate",
    "fsm_state_space",
    "fsm_transfer_function",
    "identified_parameters",
    "line_rejection",
    "loop_margins",
    "open_loop_frequency_response",
    "open_loop_response",
    "read_io_csv",
    "simulate_bench",
    "simulate_fsm_loop",
    "srivc",
    "synthesize_pi",
    "switch_on_range_s",
    "synthesize_pi_per_delay",
    "tf_from_frequency_response",
    "theoretical_parameters",
    "write_io_csv",
]
