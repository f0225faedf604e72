//! Signals to the processes a test started, sent by the `kill(2)` system call itself.
//!
//! Never through the `kill` command: procps-ng 4.0.2's (Debian 12) reads `kill -KILL -13734`
//! as `kill(-1, SIGKILL)`, keeping only the first digit of a negative process id, and as root
//! that kills every process on the machine. A dashboard test whose chromedriver had a process id
//! starting with 1 ended the whole test run that way, with no test failed.

use rustix::process::{Pid, Signal, kill_process, kill_process_group};
use std::process::Child;

/// Sends SIGTERM to `child` alone.
pub fn terminate(child: &Child) {
    let _ = kill_process(Pid::from_child(child), Signal::TERM);
}

/// Sends SIGKILL to every process of the group that `child` leads (`child` was started with
/// `process_group(0)`, so the group's id is its process id).
pub fn kill_group(child: &Child) {
    let _ = kill_process_group(Pid::from_child(child), Signal::KILL);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::process::CommandExt;
    use std::process::Command;
    use std::time::{Duration, Instant};

    fn sleeper(own_group: bool) -> Child {
        let mut cmd = Command::new("sh");
        // A grandchild too, so that the signal must reach the whole group, not just its leader.
        cmd.args(["-c", "sleep 60 & wait"]);
        if own_group {
            cmd.process_group(0);
        }
        cmd.spawn().expect("start sh")
    }

    fn exits_within(child: &mut Child, within: Duration) -> bool {
        let t = Instant::now();
        while t.elapsed() < within {
            if child.try_wait().unwrap().is_some() {
                return true;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }

    #[test]
    fn killing_a_group_ends_its_processes_and_no_others() {
        let mut group = sleeper(true);
        let mut bystander = sleeper(true);
        std::thread::sleep(Duration::from_millis(200));
        let grandchildren = |leader: &Child| -> Vec<u32> {
            let out = Command::new("pgrep").args(["-g", &leader.id().to_string(), "sleep"]).output().unwrap();
            String::from_utf8_lossy(&out.stdout).split_whitespace().map(|p| p.parse().unwrap()).collect()
        };
        let sleeps = grandchildren(&group);
        assert_eq!(sleeps.len(), 1, "the group holds sh and its sleep");

        kill_group(&group);
        assert!(exits_within(&mut group, Duration::from_secs(5)), "the group's leader was killed");
        // Gone, or a zombie that its new parent has not reaped yet.
        let dead = |pid: u32| match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
            Ok(stat) => stat.rsplit(") ").next().is_some_and(|rest| rest.starts_with('Z')),
            Err(_) => true,
        };
        let t = Instant::now();
        while !dead(sleeps[0]) && t.elapsed() < Duration::from_secs(5) {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(dead(sleeps[0]), "the group's sleep was killed too");
        assert!(bystander.try_wait().unwrap().is_none(), "a process of another group is untouched");

        terminate(&bystander);
        assert!(exits_within(&mut bystander, Duration::from_secs(5)), "SIGTERM ends a shell waiting on a child");
        kill_group(&bystander);
    }
}
