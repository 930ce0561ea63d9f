//! Tests of perception on rendered scenes with known answers.

mod pipeline;
