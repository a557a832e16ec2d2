//! FMU and SSP archives (zip): the input as an .fmu (sized, peeked at, unpacked, its
//! description read; no binary is loaded) and as an .ssp (unpacked, its system read and
//! the FMUs inside opened). Nothing may be left in the temporary folder.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    tunnel_cosim_fuzz::readers::archive(data);
});
