//! Recovery from joint failures (A5, method §8): the procedure as a state machine over
//! capabilities its driver provides ([`procedure`]), detaching broken modules with
//! self-reconfiguration where a broken module holds the robot together ([`reconfigure`]), and
//! the recovery run that drives the procedure with the CoSMO planner and the learner ([`run`]),
//! the memo of plans and re-learnings already done that runs share (`memo`), and the recovery
//! file that records a run with its inputs ([`file`](mod@file)).

pub mod file;
mod memo;
pub mod procedure;
pub mod reconfigure;
pub mod run;

pub use file::{RecoveryFile, RecoveryInputs};
pub use memo::RecoveryMemo;
pub use procedure::{
    map_gaits, recover, threshold_from_healthy, Need, Recovery, RecoveryOutcome, RecoveryParams,
    RecoveryReport, RecoveryStep, Round, ThresholdError,
};
pub use reconfigure::{detach, ModuleFate, Reconfiguration};
pub use run::{
    recover_robot, RecoveryPhase, RecoveryRun, RecoveryRunConfig, RecoveryRunNeed,
    RecoveryRunReport,
};
