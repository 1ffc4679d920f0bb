//! climb's integration tests: one binary (fast to link), modules under `suite/`.
#![allow(clippy::needless_range_loop)]

mod common;
mod suite;

#[global_allocator]
static ALLOC: common::alloc::Counting = common::alloc::Counting;
