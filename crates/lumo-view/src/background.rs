//! Work off the window's thread: an environment load, the prefiltered
//! IBL's bake. On the desktop a named thread runs the job and the window
//! keeps drawing. A browser page built without threads (wasm32, no
//! shared memory: crates/lumo-web) cannot start one, so there the job
//! runs at once on the caller's thread — its result is waiting in the
//! caller's channel exactly as a thread's would be, and every caller keeps
//! one code path; the page stalls for the job's length instead.

/// Run `job` in the background (a thread named `name`), or at once where
/// there are no threads. Err: one line, why no thread could be started.
pub fn spawn<F: FnOnce() + Send + 'static>(name: &str, job: F) -> Result<(), String> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::thread::Builder::new()
            .name(name.into())
            .spawn(job)
            .map(|_| ())
            .map_err(|e| format!("cannot start the {name} thread: {e}"))
    }
    #[cfg(target_arch = "wasm32")]
    {
        let _ = name;
        job();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_job_runs_and_its_result_arrives() {
        let (tx, rx) = std::sync::mpsc::channel();
        super::spawn("lumo-test", move || {
            let _ = tx.send(6 * 7);
        })
        .unwrap();
        assert_eq!(rx.recv_timeout(std::time::Duration::from_secs(10)), Ok(42));
    }
}
