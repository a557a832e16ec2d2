//! SystemStructure.ssd and the .ssv it binds, read from files as `SystemSpec::load`
//! reads an .ssd: the input is the .ssd, then after a NUL byte the .ssv (`p.ssv`), then
//! after another a `--param` assignment.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut parts = data.splitn(3, |&b| b == 0);
    let ssd = parts.next().unwrap_or_default();
    let ssv = parts.next().unwrap_or_default();
    let assignment = String::from_utf8_lossy(parts.next().unwrap_or_default());
    tunnel_cosim_fuzz::readers::system_description(ssd, ssv, &assignment);
});
