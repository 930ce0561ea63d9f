//! Tests of perception on rendered scenes with known answers.

mod colour;
mod parts;
mod pipeline;
mod stride;
