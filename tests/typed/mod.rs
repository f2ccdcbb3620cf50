//! The model of docs/model.md typed out apart from src/, shared by the tests that judge the
//! library's values against it: [`material`], every material's W and its derivatives.

pub mod material;
