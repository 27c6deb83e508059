//! Determinism in WebAssembly: run under `wasm-bindgen-test-runner` in node, the wasm build gives
//! exactly the native reference bits, simulations, a seeded PSO run, seeded plans and a seeded
//! route in a perturbed world alike (tests/data/reference.json, checked natively by
//! tests/determinism.rs).

#![cfg(target_arch = "wasm32")]

mod common;

use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test]
fn wasm_matches_the_native_reference_bits() {
    let reference = common::reference();
    assert_eq!(reference.simulations.len(), common::CASES.len());
    for (case, expected) in common::CASES.iter().zip(&reference.simulations) {
        assert_eq!(&common::run(case), expected, "{}", case.name);
    }
    assert_eq!(vec![common::run_pso()], reference.optimizers);
    assert_eq!(common::run_plans(), reference.plans);
    assert_eq!(common::run_routes(), reference.routes);
}

#[wasm_bindgen_test]
fn wasm_bindings_report_parse_errors_with_line() {
    let e = cosmo::wasm::check_robot("name x\nmodule a 0 0 bogus", "mine.robot").unwrap_err();
    let msg = wasm_bindgen::JsValue::from(e);
    let text = js_sys::Error::from(msg).message();
    assert_eq!(
        String::from(text),
        "mine.robot:2: unknown orientation 'bogus' (expected one of: pitch-y, pitch-x, rolled, rolled-y)"
    );
}
