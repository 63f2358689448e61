//! The planner from the outside: trajectories, the inverse models, feasibility, the crawler, the plan command and its files.

#[path = "../common/mod.rs"]
mod common;

mod budget;
mod cli_plan;
mod crawler;
mod dense_check;
mod export;
mod inverse;
mod mutations;
mod partial_eval;
mod plan_feasibility;
mod scene_file;
mod speed_guard;
mod trajectory;
