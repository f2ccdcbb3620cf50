//! Input and output: everything that touches files or text formats lives here, never in the model.
