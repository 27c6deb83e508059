//! Recovery from joint failures (A5, method §8): the procedure ([`procedure`]) and detaching
//! broken modules, with self-reconfiguration where a broken module holds the robot together
//! ([`reconfigure`]).

pub mod procedure;
pub mod reconfigure;

pub use procedure::{
    map_gaits, recover, threshold_from_healthy, Need, Recovery, RecoveryOutcome, RecoveryParams,
    RecoveryReport, RecoveryStep, Round, ThresholdError,
};
pub use reconfigure::{detach, ModuleFate, Reconfiguration};
