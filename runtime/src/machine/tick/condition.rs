//! Transition conditions, compiled from the file's names to parameter
//! indices so that evaluating them in the tick touches no strings.

/// A comparison operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compare {
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `<`
    Lt,
    /// `<=`
    Le,
}

impl Compare {
    /// Applies the operator to `a` and `b`.
    #[must_use]
    pub fn holds(self, a: f32, b: f32) -> bool {
        match self {
            Compare::Gt => a > b,
            Compare::Ge => a >= b,
            Compare::Lt => a < b,
            Compare::Le => a <= b,
        }
    }
}

/// A compiled condition.
#[derive(Debug, Clone, PartialEq)]
pub enum Condition {
    /// Always true.
    Always,
    /// Parameter `index` compared with a value.
    Compare(usize, Compare, f32),
    /// Parameter `index` is at least 0.5 (a held button, a bool that is on).
    Held(usize),
    /// Trigger parameter `index` is set (fired and not yet consumed).
    Triggered(usize),
    /// At least this many seconds in the current state.
    StateTime(f64),
    /// The current clip has reached its end since the state was entered.
    ClipEnded,
    /// At most this many seconds of the current clip are left.
    ClipRemaining(f64),
    /// All hold.
    And(Vec<Condition>),
    /// Any holds.
    Or(Vec<Condition>),
    /// The inner one does not hold.
    Not(Box<Condition>),
}

/// What a condition can look at.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// Parameter values, by index.
    pub parameters: &'a [f32],
    /// Seconds in the current state.
    pub state_time: f64,
    /// Whether the current clip has ended (or wrapped) since entering.
    pub clip_ended: bool,
    /// Seconds of the current clip left to play.
    pub clip_remaining: f64,
}

impl Condition {
    /// Whether the condition holds. Recursion over a small tree; no allocation.
    #[must_use]
    pub fn holds(&self, cx: &Context<'_>) -> bool {
        match self {
            Condition::Always => true,
            Condition::Compare(p, op, v) => op.holds(cx.parameters[*p], *v),
            Condition::Held(p) | Condition::Triggered(p) => cx.parameters[*p] >= 0.5,
            Condition::StateTime(t) => cx.state_time >= *t,
            Condition::ClipEnded => cx.clip_ended,
            Condition::ClipRemaining(t) => cx.clip_remaining <= *t,
            Condition::And(all) => all.iter().all(|c| c.holds(cx)),
            Condition::Or(any) => any.iter().any(|c| c.holds(cx)),
            Condition::Not(inner) => !inner.holds(cx),
        }
    }

    /// Whether the condition names trigger `index` anywhere in its tree:
    /// starting its transition consumes it. No allocation.
    #[must_use]
    pub fn names_trigger(&self, index: usize) -> bool {
        match self {
            Condition::Triggered(p) => *p == index,
            Condition::And(all) | Condition::Or(all) => all.iter().any(|c| c.names_trigger(index)),
            Condition::Not(inner) => inner.names_trigger(index),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trees_combine_comparisons() {
        let c = Condition::And(vec![
            Condition::Compare(0, Compare::Gt, 0.1),
            Condition::Not(Box::new(Condition::Held(1))),
            Condition::Or(vec![Condition::StateTime(0.5), Condition::ClipEnded]),
        ]);
        let holds = |speed: f32, run: f32, t: f64, ended: bool| {
            c.holds(&Context {
                parameters: &[speed, run],
                state_time: t,
                clip_ended: ended,
                clip_remaining: 1.0,
            })
        };
        assert!(holds(0.5, 0.0, 0.6, false));
        assert!(holds(0.5, 0.0, 0.0, true));
        assert!(!holds(0.5, 1.0, 0.6, false));
        assert!(!holds(0.05, 0.0, 0.6, false));
        assert!(!holds(0.5, 0.0, 0.1, false));
        let cx = Context {
            parameters: &[],
            state_time: 0.0,
            clip_ended: false,
            clip_remaining: 0.25,
        };
        assert!(Condition::ClipRemaining(0.5).holds(&cx));
        assert!(!Condition::ClipRemaining(0.1).holds(&cx));
        assert!(Condition::And(vec![]).holds(&cx));
        assert!(!Condition::Or(vec![]).holds(&cx));
    }

    #[test]
    fn triggers_hold_when_set_and_are_found_in_the_tree() {
        let c = Condition::Or(vec![
            Condition::Held(0),
            Condition::Not(Box::new(Condition::And(vec![Condition::Triggered(2)]))),
        ]);
        assert!(c.names_trigger(2));
        assert!(!c.names_trigger(0) && !c.names_trigger(1));
        fn cx(values: &[f32]) -> Context<'_> {
            Context {
                parameters: values,
                state_time: 0.0,
                clip_ended: false,
                clip_remaining: 1.0,
            }
        }
        assert!(Condition::Triggered(1).holds(&cx(&[0.0, 1.0])));
        assert!(!Condition::Triggered(1).holds(&cx(&[1.0, 0.0])));
    }
}
