//! Hostile input, one file a family: each test reproduces a way the tool once misbehaved (a wrong
//! exit code, a silent wrong answer, a message without the bad value) and pins what it does now.

mod cli;
mod fit;
mod roots;
mod sweeps;
