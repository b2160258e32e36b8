//! The tidy dataset of en-echelon measurements.
