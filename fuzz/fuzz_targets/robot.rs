#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    cosmo::fuzz::robot(data);
});
