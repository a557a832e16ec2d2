//! modelDescription.xml, FMI 2.0 and 3.0: `ModelDescription::parse` and the FMI 3.0
//! reader on any text, then every query the master makes of what they return.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(xml) = std::str::from_utf8(data) {
        tunnel_cosim_fuzz::readers::model_description(xml);
    }
});
