//! The Terrain FMU binary; the model is `robot_models::Terrain`.
fmi2_export::export_fmu!(robot_models::Terrain);
