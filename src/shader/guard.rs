//! What stands between hostile input and the program: the parser's thread with its time
//! budget and its panics caught, and naga's SPIR-V writer tried once where its panic is
//! an error about the file.

use super::compose::Composition;
use super::diagnostics::{Diagnostic, Severity};
use std::time::Duration;

/// Runs `f` on a thread with a large stack, turning a panic into an error and giving up
/// after `budget`, so that hostile input (deep nesting, huge files) can neither take the
/// program down nor hold it. A thread given up on runs on to its end, unwatched.
pub(super) fn guarded<T: Send + 'static>(
    budget: Duration,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, String> {
    // a panic on these threads is reported as the file's error: not printed as a crash
    static QUIET: std::sync::Once = std::sync::Once::new();
    QUIET.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if std::thread::current().name() == Some("shader-parse") {
                log::debug!("a shader's parse or validation panicked: {info}");
            } else {
                previous(info);
            }
        }));
    });
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("shader-parse".into())
        .stack_size(256 << 20)
        .spawn(move || {
            let _ = tx.send(std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)));
        })
        .map_err(|e| format!("cannot start the parser thread: {e}"))?;
    match rx.recv_timeout(budget) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(p)) => Err(format!(
            "naga (the WGSL parser and validator) failed on this input: {}",
            panic_message(&*p)
        )),
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Err(format!(
            "validating this file took longer than {} s: it is too large or too complex for the live loop",
            budget.as_secs()
        )),
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => Err("the WGSL parser stopped".into()),
    }
}

/// naga's SPIR-V writer, which wgpu runs for every Vulkan pipeline, panics on a few
/// modules that validate (a struct's member passed as a pointer argument, as GLSL's
/// `out` parameters are): written once here, where a panic is an error about the file,
/// and not later in the frame's thread, where it would end the program.
pub(super) fn check_spirv(
    c: &Composition,
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
) -> Result<(), Vec<Diagnostic>> {
    let options = naga::back::spv::Options::default();
    let written = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        naga::back::spv::write_vec(module, info, &options, None)
    }));
    let why = match written {
        Ok(_) => return Ok(()),
        Err(p) => panic_message(&*p),
    };
    let mut d = c.diagnostic(
        Severity::Error,
        &format!(
            "naga's SPIR-V writer, which turns shaders into what Vulkan drivers run, fails on this shader \
             ({why}): a bug of naga's, not of the shader"
        ),
        None,
    );
    d.notes.push(
        "a known cause: a struct's member passed as an `out`/`inout` argument (`f(m.color)`); pass a local \
         variable and copy it into the member after the call"
            .into(),
    );
    Err(vec![d])
}

/// A panic's message.
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Validation past its budget is called off with a plain error, not waited for.
    #[test]
    fn the_time_budget_ends_a_slow_validation() {
        let t0 = std::time::Instant::now();
        let r = guarded(Duration::from_millis(50), || std::thread::sleep(Duration::from_secs(3)));
        assert!(t0.elapsed() < Duration::from_secs(1));
        assert!(r.unwrap_err().contains("took longer than"));
        let r = guarded(Duration::from_secs(5), || panic!("boom"));
        assert!(r.unwrap_err().contains("boom"));
    }
}
