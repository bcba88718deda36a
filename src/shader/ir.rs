//! Walks over naga's statement trees, shared by the checks of a composed module and the
//! inspector's instrumentation.

use naga::{Block, Statement};

/// Calls `f` on every statement of `block` and of the blocks inside it, in the order of
/// the source (a statement before those nested in it, and those before the next).
pub(crate) fn each_statement(block: &Block, f: &mut dyn FnMut(&Statement)) {
    for s in block.iter() {
        f(s);
        match s {
            Statement::Block(b) => each_statement(b, f),
            Statement::If { accept, reject, .. } => {
                each_statement(accept, f);
                each_statement(reject, f);
            }
            Statement::Switch { cases, .. } => cases.iter().for_each(|c| each_statement(&c.body, f)),
            Statement::Loop { body, continuing, .. } => {
                each_statement(body, f);
                each_statement(continuing, f);
            }
            _ => {}
        }
    }
}

/// [`each_statement`], with each statement to change.
pub(crate) fn each_statement_mut(block: &mut Block, f: &mut dyn FnMut(&mut Statement)) {
    for (s, _) in block.span_iter_mut() {
        f(s);
        match s {
            Statement::Block(b) => each_statement_mut(b, f),
            Statement::If { accept, reject, .. } => {
                each_statement_mut(accept, f);
                each_statement_mut(reject, f);
            }
            Statement::Switch { cases, .. } => cases.iter_mut().for_each(|c| each_statement_mut(&mut c.body, f)),
            Statement::Loop { body, continuing, .. } => {
                each_statement_mut(body, f);
                each_statement_mut(continuing, f);
            }
            _ => {}
        }
    }
}
