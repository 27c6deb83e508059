//! Recovery from joint failures (A5, SPEC §8). So far: detaching broken modules, with
//! self-reconfiguration where a broken module holds the robot together ([`reconfigure`]).

pub mod reconfigure;

pub use reconfigure::{detach, ModuleFate, Reconfiguration};
