//! The FnnPidController FMU binary; the model is `robot_models::FnnPidController`.
fmi2_export::export_fmu!(robot_models::FnnPidController);
