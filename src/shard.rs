//! Shards: one machine's part of a job that many share. A test case belongs to shard
//! `hash(name) mod N`, so adding a case moves no other; a frame sequence is cut into N
//! contiguous chunks. The shard comes from `--shard M/N`, or from a job array's
//! environment (Slurm, Kubernetes Indexed Jobs).

/// One of `count` shards, `index` from 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// `M/N`, M from 1 to N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (m, n) = s
            .split_once('/')
            .ok_or_else(|| format!("a shard is M/N (the M-th of N, from 1), like 2/4; not {s:?}"))?;
        let m: u32 = m
            .trim()
            .parse()
            .map_err(|_| format!("{m:?} in the shard {s:?} is not a whole number"))?;
        let n: u32 = n
            .trim()
            .parse()
            .map_err(|_| format!("{n:?} in the shard {s:?} is not a whole number"))?;
        if n == 0 || m == 0 || m > n {
            return Err(format!("the shard {s:?} needs 1 ≤ M ≤ N"));
        }
        Ok(Shard { index: m - 1, count: n })
    }

    /// Whether the case `name` is in this shard.
    pub fn holds(&self, name: &str) -> bool {
        (mix(fnv1a(name.as_bytes())) % self.count as u64) as u32 == self.index
    }

    /// This shard's contiguous part of `len` items: the M-th of N chunks whose sizes
    /// differ by at most one, the larger first.
    pub fn chunk(&self, len: usize) -> std::ops::Range<usize> {
        let (n, i) = (self.count as usize, self.index as usize);
        let (base, extra) = (len / n, len % n);
        let start = i * base + i.min(extra);
        start..start + base + usize::from(i < extra)
    }

    /// "2/4", 1-based.
    pub fn label(&self) -> String {
        format!("{}/{}", self.index + 1, self.count)
    }
}

/// SplitMix64's finaliser: FNV-1a's low bits alone are weak (its lowest bit is the
/// parity of the bytes' lowest bits), and a shard is the hash modulo a small N.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// FNV-1a, 64-bit: a hash that every build and machine computes the same.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A job array's environment that names no shard of this process.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    #[error("{name}={value:?} is not a whole number")]
    NotANumber { name: String, value: String },
    #[error("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: give --shard-count N")]
    NoTaskCount,
    #[error(
        "SLURM_ARRAY_TASK_ID {id} is not one of the array's {count} ids (from {min}, by steps of {step}): use \
         --array=0-{} or give --shard",
        count.saturating_sub(1)
    )]
    OutsideArray { id: u64, min: u64, step: u64, count: u64 },
    #[error(
        "the job array's ids have gaps (SLURM_ARRAY_TASK_MIN {min}, _MAX {max}, _STEP {step}, {count} tasks, as \
         --array=0,1,3,4 gives): rastertoy maps a task to its part by its place in the array, which a list with \
         gaps does not give; submit a range (--array=0-{}, or A-B:STEP), or give each task --shard M/N",
        count.saturating_sub(1)
    )]
    Gaps { min: u64, max: u64, step: u64, count: u64 },
    #[error("{name}={count} is more tasks than rastertoy shards a job into (1 to {})", u32::MAX)]
    TaskCount { name: &'static str, count: u64 },
    #[error("SLURM_ARRAY_TASK_STEP=0: a job array steps by 1 or more")]
    ZeroStep,
    #[error("JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job): give --shard-count N, the Job's completions")]
    NoShardCount,
    #[error("JOB_COMPLETION_INDEX {index} is not below --shard-count {count}")]
    IndexPastCount { index: u64, count: u32 },
}

/// The shard a job array gives this process, and where it came from: Slurm's
/// `SLURM_ARRAY_TASK_ID` (its place in the array from `SLURM_ARRAY_TASK_MIN`, `_MAX`,
/// `_STEP` and `_COUNT`, which Slurm sets in every task: `--array=0-6:2` has 4 tasks,
/// and id 4 is the third), or Kubernetes' `JOB_COMPLETION_INDEX` (from 0) with
/// `shard_count` (`--shard-count`). An array with gaps (`--array=0,1,3,4`) is refused: its
/// ids do not say their places. Ok(None): neither is set. `env` reads a variable.
pub fn from_env(
    env: impl Fn(&str) -> Option<String>,
    shard_count: Option<u32>,
) -> Result<Option<(Shard, String)>, ShardError> {
    let number = |name: &str| -> Result<Option<u64>, ShardError> {
        env(name)
            .map(|v| {
                v.trim().parse::<u64>().map_err(|_| ShardError::NotANumber {
                    name: name.to_string(),
                    value: v.clone(),
                })
            })
            .transpose()
    };
    if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        let tasks = number("SLURM_ARRAY_TASK_COUNT")?;
        let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let max = number("SLURM_ARRAY_TASK_MAX")?;
        let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
        if step == 0 {
            return Err(ShardError::ZeroStep);
        }
        let count = match (shard_count, tasks) {
            (Some(n), _) => n as u64,
            (None, Some(c)) => c,
            (None, None) => return Err(ShardError::NoTaskCount),
        };
        if count == 0 || count > u32::MAX as u64 {
            return Err(ShardError::TaskCount {
                name: "SLURM_ARRAY_TASK_COUNT",
                count,
            });
        }
        // the ids min, min + step, …, max are the tasks' places, when they are all the tasks
        if let (Some(max), Some(tasks)) = (max, tasks) {
            let regular = max >= min && (max - min) % step == 0 && (max - min) / step + 1 == tasks;
            if !regular {
                return Err(ShardError::Gaps {
                    min,
                    max,
                    step,
                    count: tasks,
                });
            }
        }
        let index = id
            .checked_sub(min)
            .filter(|&o| o % step == 0)
            .map(|o| o / step)
            .filter(|&i| i < count)
            .ok_or(ShardError::OutsideArray { id, min, step, count })?;
        let shard = Shard {
            index: index as u32,
            count: count as u32,
        };
        let stepped = if step == 1 {
            String::new()
        } else {
            format!(" by steps of {step}")
        };
        return Ok(Some((
            shard,
            format!("SLURM_ARRAY_TASK_ID={id} (from {min}{stepped}, {count} tasks)"),
        )));
    }
    if let Some(i) = number("JOB_COMPLETION_INDEX")? {
        let Some(n) = shard_count else {
            return Err(ShardError::NoShardCount);
        };
        if n == 0 || i >= n as u64 {
            return Err(ShardError::IndexPastCount { index: i, count: n });
        }
        return Ok(Some((
            Shard {
                index: i as u32,
                count: n,
            },
            format!("JOB_COMPLETION_INDEX={i} of --shard-count {n}"),
        )));
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("group{}/case-{i}", i % 3)).collect()
    }

    #[test]
    fn shards_partition_the_cases_and_an_added_case_moves_no_other() {
        for count in 1..=5u32 {
            let before = names(40);
            let mut after = before.clone();
            after.push("new/case".into());
            for all in [&before, &after] {
                let mut seen = vec![0; all.len()];
                for index in 0..count {
                    let s = Shard { index, count };
                    for (k, name) in all.iter().enumerate() {
                        if s.holds(name) {
                            seen[k] += 1;
                        }
                    }
                }
                assert!(seen.iter().all(|&n| n == 1), "N = {count}: {seen:?}");
            }
            for index in 0..count {
                let s = Shard { index, count };
                let b: Vec<_> = before.iter().filter(|n| s.holds(n)).collect();
                let a: Vec<_> = after.iter().filter(|n| s.holds(n) && *n != "new/case").collect();
                assert_eq!(a, b, "shard {} moved", s.label());
            }
        }
    }

    #[test]
    fn small_suites_spread_over_the_shards() {
        // FNV-1a alone put all of these in one of two shards
        let names = ["one", "two", "three", "four", "five", "six", "seven", "eight"];
        let first = names.iter().filter(|n| Shard { index: 0, count: 2 }.holds(n)).count();
        assert!((2..=6).contains(&first), "{first} of 8 in shard 1/2");
    }

    #[test]
    fn chunks_are_contiguous_and_cover_every_item_once() {
        for len in 0..30usize {
            for count in 1..=6u32 {
                let mut next = 0;
                for index in 0..count {
                    let c = Shard { index, count }.chunk(len);
                    assert_eq!(c.start, next, "len {len}, {}/{count}", index + 1);
                    assert!(c.len() == len / count as usize || c.len() == len / count as usize + 1);
                    next = c.end;
                }
                assert_eq!(next, len);
            }
        }
    }

    #[test]
    fn parse_and_environments() {
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 1, count: 4 }));
        for bad in ["0/3", "4/3", "1/0", "x/2", "2", "1/2/3", ""] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| pairs.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
        };
        let slurm = from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "5"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_MIN", "3"),
            ]),
            None,
        );
        assert_eq!(slurm.unwrap().unwrap().0, Shard { index: 2, count: 4 });
        assert!(from_env(
            env(&[("SLURM_ARRAY_TASK_ID", "9"), ("SLURM_ARRAY_TASK_COUNT", "4")]),
            None
        )
        .is_err());
        let k8s = from_env(env(&[("JOB_COMPLETION_INDEX", "0")]), Some(3));
        assert_eq!(k8s.unwrap().unwrap().0, Shard { index: 0, count: 3 });
        assert!(from_env(env(&[("JOB_COMPLETION_INDEX", "0")]), None).is_err());
        // --array=0-6:2: ids 0, 2, 4, 6 are tasks 1 to 4 of 4
        let stepped = |id: &'static str| {
            from_env(
                move |k: &str| {
                    [
                        ("SLURM_ARRAY_TASK_ID", id),
                        ("SLURM_ARRAY_TASK_COUNT", "4"),
                        ("SLURM_ARRAY_TASK_MIN", "0"),
                        ("SLURM_ARRAY_TASK_MAX", "6"),
                        ("SLURM_ARRAY_TASK_STEP", "2"),
                    ]
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
                },
                None,
            )
        };
        for (id, index) in [("0", 0), ("2", 1), ("4", 2), ("6", 3)] {
            assert_eq!(stepped(id).unwrap().unwrap().0, Shard { index, count: 4 }, "id {id}");
        }
        assert!(matches!(stepped("3"), Err(ShardError::OutsideArray { .. })));
        // --array=0,1,3,4: four tasks between 0 and 4, a gap at 2
        let gaps = from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_MAX", "4"),
                ("SLURM_ARRAY_TASK_STEP", "1"),
            ]),
            None,
        );
        assert!(matches!(gaps, Err(ShardError::Gaps { .. })), "{gaps:?}");
        // 2^32 and 2^32 + 1 tasks: refused, not divided by zero or wrapped to one task
        for count in ["4294967296", "4294967297"] {
            let e = from_env(
                move |k: &str| match k {
                    "SLURM_ARRAY_TASK_ID" => Some("0".into()),
                    "SLURM_ARRAY_TASK_COUNT" => Some(count.into()),
                    _ => None,
                },
                None,
            );
            assert!(matches!(e, Err(ShardError::TaskCount { .. })), "{count}: {e:?}");
        }
        assert!(from_env(env(&[("JOB_COMPLETION_INDEX", "3")]), Some(3)).is_err());
        assert_eq!(from_env(env(&[]), Some(3)), Ok(None));
    }
}
