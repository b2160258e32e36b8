//! The `sbatch` array script of `riedel sweep --slurm`: one array task per run to do, each task
//! running `riedel sweep ... --task $SLURM_ARRAY_TASK_ID` with the CPUs Slurm gave it, its log in
//! the run's folder. A pure function of its inputs (no date, no host), so the same sweep writes
//! the same script.

use std::path::Path;

use anyhow::{Result, bail, ensure};

/// Resources and placement of the array job (`#SBATCH` lines).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlurmOptions {
    /// `--job-name`.
    pub job_name: String,
    /// `--cpus-per-task` (also the task's `--threads`).
    pub cpus_per_task: usize,
    /// `--time` (e.g. `02:00:00`), none: the partition's default.
    pub time: Option<String>,
    /// `--mem` (per node, e.g. `4G`), none: the partition's default.
    pub mem: Option<String>,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--account`.
    pub account: Option<String>,
    /// At most this many tasks at once (`--array=...%N`).
    pub throttle: Option<usize>,
}

/// One array task: its index (the run's 1-based position in the sweep's list) and folder.
#[derive(Debug, Clone, PartialEq)]
pub struct ArrayTask {
    /// `$SLURM_ARRAY_TASK_ID`, the `--task` of `riedel sweep`.
    pub index: usize,
    /// The run's id (in a comment).
    pub id: String,
    /// The run's folder (its log goes there), relative to `workdir` or absolute.
    pub folder: String,
}

/// Quote for a POSIX shell: `'...'` with each `'` as `'\''`.
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_./=:,+%@".contains(&b))
    {
        return s.to_string();
    }
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The `--array` value: the indices as ascending ranges (`1-3,5`), with `%throttle`.
pub fn array_spec(indices: &[usize], throttle: Option<usize>) -> String {
    let mut idx = indices.to_vec();
    idx.sort_unstable();
    idx.dedup();
    let mut parts = Vec::new();
    let mut k = 0;
    while k < idx.len() {
        let a = idx[k];
        let mut b = a;
        while k + 1 < idx.len() && idx[k + 1] == b + 1 {
            k += 1;
            b = idx[k];
        }
        parts.push(if a == b {
            a.to_string()
        } else {
            format!("{a}-{b}")
        });
        k += 1;
    }
    let mut s = parts.join(",");
    if let Some(t) = throttle {
        s.push_str(&format!("%{t}"));
    }
    s
}

fn check_value(flag: &str, v: &str) -> Result<()> {
    ensure!(
        !v.is_empty() && !v.chars().any(|c| c.is_whitespace() || c.is_control()),
        "{flag} `{v}` must be one word (no spaces)"
    );
    Ok(())
}

/// The script. `riedel` is the binary the tasks run, `sweep_args` the arguments of the sweep
/// (configs, `--seeds`, `--out`, ...: the same list, so task N is run N), `workdir` the
/// directory the tasks start in (`#SBATCH --chdir`), `log_dir` where Slurm's own per-task files go
/// (`%A_%a.out`: what Slurm says, e.g. a time limit; the task's output goes to its run's folder).
pub fn sbatch_script(
    o: &SlurmOptions,
    tasks: &[ArrayTask],
    riedel: &Path,
    sweep_args: &[String],
    workdir: &Path,
    log_dir: &Path,
) -> Result<String> {
    if tasks.is_empty() {
        bail!("no runs to submit");
    }
    ensure!(o.cpus_per_task >= 1, "--cpus-per-task = 0 must be >= 1");
    if let Some(t) = o.throttle {
        ensure!(t >= 1, "--throttle = 0 must be >= 1");
    }
    check_value("--job-name", &o.job_name)?;
    for (flag, v) in [
        ("--time", &o.time),
        ("--mem", &o.mem),
        ("--partition", &o.partition),
        ("--account", &o.account),
    ] {
        if let Some(v) = v {
            check_value(flag, v)?;
        }
    }
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    s.push_str(&format!(
        "# Written by `riedel sweep --slurm`: {} array task(s), one per run to do; task N runs\n\
         # run N of the sweep's list (`riedel sweep ... --list`). Submit with `sbatch THIS`, then\n\
         # `riedel sweep ... --collect` once they are done.\n",
        tasks.len()
    ));
    let mut sb = |k: &str, v: &str| s.push_str(&format!("#SBATCH --{k}={v}\n"));
    sb("job-name", &o.job_name);
    sb(
        "array",
        &array_spec(
            &tasks.iter().map(|t| t.index).collect::<Vec<_>>(),
            o.throttle,
        ),
    );
    sb("ntasks", "1");
    sb("cpus-per-task", &o.cpus_per_task.to_string());
    if let Some(v) = &o.time {
        sb("time", v);
    }
    if let Some(v) = &o.mem {
        sb("mem", v);
    }
    if let Some(v) = &o.partition {
        sb("partition", v);
    }
    if let Some(v) = &o.account {
        sb("account", v);
    }
    sb("chdir", &shell_quote(&workdir.display().to_string()));
    sb(
        "output",
        &shell_quote(&log_dir.join("%A_%a.out").display().to_string()),
    );
    s.push_str("set -eu\n");
    s.push_str("case \"${SLURM_ARRAY_TASK_ID:?not a Slurm array task}\" in\n");
    for t in tasks {
        s.push_str(&format!(
            "  {}) dir={} ;; # {}\n",
            t.index,
            shell_quote(&t.folder),
            t.id
        ));
    }
    s.push_str(
        "  *) echo \"task $SLURM_ARRAY_TASK_ID is not a run of this sweep\" >&2; exit 2 ;;\nesac\n",
    );
    s.push_str("mkdir -p \"$dir\"\n");
    s.push_str("log=\"$dir/slurm-${SLURM_ARRAY_JOB_ID:-local}_${SLURM_ARRAY_TASK_ID}.log\"\n");
    s.push_str(
        "echo \"task $SLURM_ARRAY_TASK_ID of job ${SLURM_ARRAY_JOB_ID:-local} on $(hostname), ${SLURM_CPUS_PER_TASK:-1} CPU(s), log $log\"\n",
    );
    let args: Vec<String> = sweep_args.iter().map(|a| shell_quote(a)).collect();
    s.push_str(&format!(
        "exec {} sweep {} --task \"$SLURM_ARRAY_TASK_ID\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" >\"$log\" 2>&1\n",
        shell_quote(&riedel.display().to_string()),
        args.join(" ")
    ));
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_ranges_and_throttle() {
        assert_eq!(array_spec(&[1, 2, 3, 5, 7, 8], None), "1-3,5,7-8");
        assert_eq!(array_spec(&[4, 2, 3], Some(2)), "2-4%2");
        assert_eq!(array_spec(&[9], None), "9");
    }

    #[test]
    fn quoting_survives_spaces_and_quotes() {
        assert_eq!(shell_quote("runs/a_b"), "runs/a_b");
        assert_eq!(shell_quote("my runs"), "'my runs'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote(""), "''");
    }

    #[test]
    fn script_has_one_case_per_task_and_the_resources() {
        let o = SlurmOptions {
            job_name: "riedel-sweep".into(),
            cpus_per_task: 4,
            time: Some("02:00:00".into()),
            mem: Some("8G".into()),
            partition: None,
            account: Some("proj1".into()),
            throttle: Some(10),
        };
        let tasks = [
            ArrayTask {
                index: 2,
                id: "A/seed2".into(),
                folder: "runs/A/seed2".into(),
            },
            ArrayTask {
                index: 3,
                id: "A/seed3".into(),
                folder: "runs/A/seed3".into(),
            },
        ];
        let s = sbatch_script(
            &o,
            &tasks,
            Path::new("/opt/riedel"),
            &["sims/A.toml".into(), "--seeds".into(), "1-3".into()],
            Path::new("/home/u/study"),
            Path::new("/home/u/study/runs/slurm"),
        )
        .unwrap();
        for line in [
            "#SBATCH --array=2-3%10\n",
            "#SBATCH --cpus-per-task=4\n",
            "#SBATCH --time=02:00:00\n",
            "#SBATCH --mem=8G\n",
            "#SBATCH --account=proj1\n",
            "#SBATCH --chdir=/home/u/study\n",
            "#SBATCH --output=/home/u/study/runs/slurm/%A_%a.out\n",
            "  2) dir=runs/A/seed2 ;; # A/seed2\n",
            "exec /opt/riedel sweep sims/A.toml --seeds 1-3 --task \"$SLURM_ARRAY_TASK_ID\" --threads \"${SLURM_CPUS_PER_TASK:-1}\"",
        ] {
            assert!(s.contains(line), "missing {line:?} in\n{s}");
        }
        assert!(!s.contains("--partition"), "{s}");
        let bad = SlurmOptions {
            time: Some("1 h".into()),
            ..o.clone()
        };
        let e = sbatch_script(
            &bad,
            &tasks,
            Path::new("r"),
            &[],
            Path::new("."),
            Path::new("."),
        )
        .unwrap_err();
        assert!(e.to_string().contains("--time `1 h`"), "{e}");
        assert!(
            sbatch_script(&o, &[], Path::new("r"), &[], Path::new("."), Path::new(".")).is_err()
        );
    }
}
