//! Determinism natively: repeated runs agree bit for bit, and agree with the reference bits in
//! tests/data/reference.json, which the wasm test (tests/wasm.rs) checks the WebAssembly build
//! against: native == reference == wasm.
//!
//! After a deliberate change to the simulation, regenerate the reference with
//! `COSMO_BLESS=1 cargo test --test determinism` and commit it with the change.

#![cfg(not(target_arch = "wasm32"))]

mod common;

#[test]
fn repeated_runs_are_bit_identical() {
    for case in &common::CASES {
        assert_eq!(common::run(case), common::run(case), "{}", case.name);
    }
    assert_eq!(common::run_pso(), common::run_pso());
    assert_eq!(common::run_plans(), common::run_plans());
    assert_eq!(common::run_routes(), common::run_routes());
}

#[test]
fn native_matches_the_reference_bits() {
    let outcomes = common::Reference {
        simulations: common::CASES.iter().map(common::run).collect(),
        optimizers: vec![common::run_pso()],
        plans: common::run_plans(),
        routes: common::run_routes(),
    };
    if std::env::var_os("COSMO_BLESS").is_some() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/reference.json");
        std::fs::write(
            path,
            serde_json::to_string_pretty(&outcomes).unwrap() + "\n",
        )
        .unwrap();
        return;
    }
    assert_eq!(
        outcomes,
        common::reference(),
        "the simulation no longer gives the reference bits; if that is intended, \
         regenerate them with COSMO_BLESS=1 cargo test --test determinism"
    );
}
