//! The TrackedRobot FMU binary; the model is `robot_models::TrackedRobot`.
fmi2_export::export_fmu!(robot_models::TrackedRobot);
