//! The plan validator: checks a plan against an instance with code that shares nothing with the encoder.
