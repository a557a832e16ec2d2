//! The Sensors FMU binary; the model is `robot_models::Sensors`.
fmi2_export::export_fmu!(robot_models::Sensors);
