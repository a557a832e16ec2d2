//! FMI 2.0 and 3.0 call sequences into the FnnPidController FMU, through the C functions its binary
//! exports (`export_fmu!` below defines them in this target as in the FMU):
//! see `tunnel_cosim_fuzz::calls`.
#![no_main]

fmi2_export::export_fmu!(robot_models::FnnPidController);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    tunnel_cosim_fuzz::calls::run::<robot_models::FnnPidController>(data);
});
