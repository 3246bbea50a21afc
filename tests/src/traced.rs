//! A lane that records every branch decision (min/max choice, abs and sign, rounding, select),
//! so a test can tell whether two points lie on the same smooth piece of the field.

use std::cell::RefCell;

use sdf_dsl::eval::Lane;

thread_local! {
    static TRACE: RefCell<Vec<i64>> = const { RefCell::new(Vec::new()) };
    static ROUNDS: RefCell<Vec<i64>> = const { RefCell::new(Vec::new()) };
}

fn note(v: i64) {
    TRACE.with(|t| t.borrow_mut().push(v));
}

/// Runs `f` and returns its result with the branch decisions it made.
pub fn trace<R>(f: impl FnOnce() -> R) -> (R, Vec<i64>) {
    let (r, branches, _) = trace_rounds(f);
    (r, branches)
}

/// As [`trace`], also returning the results of `round` separately (the only decisions that
/// make the field itself jump, in a repetition that does not fit its cell).
pub fn trace_rounds<R>(f: impl FnOnce() -> R) -> (R, Vec<i64>, Vec<i64>) {
    TRACE.with(|t| t.borrow_mut().clear());
    ROUNDS.with(|t| t.borrow_mut().clear());
    let r = f();
    let branches = TRACE.with(|t| std::mem::take(&mut *t.borrow_mut()));
    let rounds = ROUNDS.with(|t| std::mem::take(&mut *t.borrow_mut()));
    (r, branches, rounds)
}

#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub struct Traced(pub f64);

impl Lane for Traced {
    type Bool = bool;
    fn from_f32(c: f32) -> Self {
        Traced(c as f64)
    }
    fn truth(b: bool) -> bool {
        b
    }
    fn add(self, o: Self) -> Self {
        Traced(self.0 + o.0)
    }
    fn sub(self, o: Self) -> Self {
        Traced(self.0 - o.0)
    }
    fn mul(self, o: Self) -> Self {
        Traced(self.0 * o.0)
    }
    fn div(self, o: Self) -> Self {
        Traced(self.0 / o.0)
    }
    fn min(self, o: Self) -> Self {
        note((o.0 < self.0) as i64);
        Traced(self.0.min(o.0))
    }
    fn max(self, o: Self) -> Self {
        note((o.0 > self.0) as i64);
        Traced(self.0.max(o.0))
    }
    fn neg(self) -> Self {
        Traced(-self.0)
    }
    fn abs(self) -> Self {
        note((self.0 < 0.0) as i64);
        Traced(self.0.abs())
    }
    fn sqrt(self) -> Self {
        note((self.0 <= 0.0) as i64);
        Traced(self.0.max(0.0).sqrt())
    }
    fn square(self) -> Self {
        Traced(self.0 * self.0)
    }
    fn sin(self) -> Self {
        // The range reduction does not change the value of sin: no decision to record.
        Traced(self.0.sin())
    }
    fn cos(self) -> Self {
        Traced(self.0.cos())
    }
    fn round(self) -> Self {
        let r = self.0.round_ties_even();
        note(r as i64);
        ROUNDS.with(|t| t.borrow_mut().push(r as i64));
        Traced(r)
    }
    fn sign(self) -> Self {
        let s = Lane::sign(self.0);
        note(s as i64);
        Traced(s)
    }
    fn lt(self, o: Self) -> bool {
        let b = self.0 < o.0;
        note(b as i64);
        b
    }
    fn select(cond: bool, if_true: Self, if_false: Self) -> Self {
        if cond { if_true } else { if_false }
    }
}
