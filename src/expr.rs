//! User expressions in case files: a value such as `"-cos(2*pi*x)*sin(2*pi*y)"` or
//! `"0.1*sin(2*pi*t)"`, compiled once and evaluated many times.
//!
//! # The crate underneath, and why
//! Evaluation is done by [`exmex`] (MIT OR Apache-2.0). It is actively maintained (`fasteval`
//! and `meval` have had no release for years; `evalexpr` is AGPL), it compiles an expression
//! to a flat array of numbers and operators that evaluates without allocating for expressions
//! of up to 32 operands, and its default operators are the ones a case needs.
//!
//! exmex reports errors without a position and, by its own definition, gives unary operators
//! priority over `^` (`-2^2 = 4`), evaluates `2^3^2` as `(2^3)^2 = 64` and reads no exponent
//! notation (`1e-3`). So this module puts its own small parser in front: it tokenizes the text,
//! checks it against the grammar below, resolves each name (variable, constant or function) and
//! reports the first problem with its exact 1-based column (counted in characters). Only then it
//! hands exmex a fully parenthesised rewrite in which every precedence is explicit; exmex's own
//! priorities never decide anything.
//!
//! # The language
//! - numbers: `2`, `0.5`, `.5`, `5.`, `1e-3`, `2.5E+4`;
//! - the variables the caller names (e.g. `x, y, z, t`) and the constants `pi` and `e`
//!   (a variable of the same name would win);
//! - `+ - * /` with the usual precedence and left to right; `^` binds tighter than a sign and
//!   groups right to left, as in mathematics: `-2^2 = -4`, `2^3^2 = 2^9 = 512`, `2^-1 = 0.5`;
//! - functions of one argument: `sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh
//!   exp ln log (= ln) log2 log10 sqrt cbrt abs signum floor ceil round trunc fract`;
//!   of two: `atan2(y, x) min(a, b) max(a, b)`. A call needs its parentheses.
//!
//! Evaluation never fails: a value that is NaN or infinite (`sqrt(-1)`, `1/x` at `x = 0`) is
//! returned as it is, and rejecting it is the caller's concern.
//!
//! # Errors
//! Each is an [`Error::Input`] that names the case key, quotes the text and gives the column:
//! ```text
//! initial.pressure = "cos(4*pi*q)": unknown variable `q` at column 10; the variables are x, y, z, t (and constants pi, e)
//! initial.pressure = "cos(4*pi*x))": cannot parse at column 12: unexpected `)`
//! initial.pressure = "cosh2(x)": unknown function `cosh2` at column 1; the functions are sin, cos, ...
//! ```

use crate::base::error::{Error, Result};
use exmex::prelude::*;
use exmex::{FloatOpsFactory, MatchLiteral, literal_matcher_from_pattern};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

literal_matcher_from_pattern!(Decimal, r"^([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?");

/// exmex's compiled form, reading numbers in exponent notation too.
type Flat = FlatEx<f64, FloatOpsFactory<f64>, Decimal>;

const CONSTANTS: [(&str, f64); 2] = [("pi", std::f64::consts::PI), ("e", std::f64::consts::E)];

/// Functions of one argument; each is exmex's operator of the same name.
const UNARY: [&str; 26] = [
    "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh", "acosh", "atanh",
    "exp", "ln", "log", "log2", "log10", "sqrt", "cbrt", "abs", "signum", "floor", "ceil", "round",
    "trunc", "fract",
];
/// Functions of two arguments; exmex writes them as infix operators, `(a)atan2(b)`.
const BINARY: [&str; 3] = ["atan2", "min", "max"];

/// Parentheses and calls nest at most this deep (a bound on the parser's recursion).
const MAX_DEPTH: usize = 64;

/// A compiled expression over a fixed list of variables.
#[derive(Clone, Debug)]
pub struct Expr {
    text: String,
    variables: Vec<String>,
    /// `used[i]`: the text names `variables[i]`.
    used: Vec<bool>,
    compiled: Compiled,
}

#[derive(Clone, Debug)]
enum Compiled {
    /// No variable is used: the value, computed once.
    Constant(f64),
    /// `slots[k]` is the index in the caller's values of exmex's k-th variable (exmex orders
    /// its variables by name).
    Flat { flat: Box<Flat>, slots: Vec<usize> },
}

impl Expr {
    /// Parses and compiles `text`. `key` names the case key in errors (e.g.
    /// `"initial.velocity[0]"`); `variables` are the names [`eval`](Self::eval)'s values stand
    /// for, in that order, e.g. `&["x", "y", "z", "t"]`.
    pub fn parse(text: &str, key: &str, variables: &[&str]) -> Result<Expr> {
        let fail = |problem: Problem| Error::input(problem.message(text, key, variables));
        let tokens = tokenize(text).map_err(fail)?;
        let node = Parser::new(&tokens, text, variables)
            .parse()
            .map_err(fail)?;
        let mut used = vec![false; variables.len()];
        node.mark_used(&mut used);
        let compiled = compile(&node, variables, &used).map_err(|err| {
            Error::input(format!(
                "{key} = {text:?}: the expression library rejected the checked text ({err}); \
                 this is a bug in sph"
            ))
        })?;
        Ok(Expr {
            text: text.to_string(),
            variables: variables.iter().map(|v| v.to_string()).collect(),
            used,
            compiled,
        })
    }

    /// An expression that is the number `value` (its text is the number as Rust prints it).
    pub fn constant(value: f64, variables: &[&str]) -> Expr {
        Expr {
            text: value.to_string(),
            variables: variables.iter().map(|v| v.to_string()).collect(),
            used: vec![false; variables.len()],
            compiled: Compiled::Constant(value),
        }
    }

    /// The value at `values`, given in the order of the variables passed to
    /// [`parse`](Self::parse). NaN or infinity is returned as it is.
    ///
    /// # Panics
    /// If `values` is shorter than the list of variables (a bug in the caller, not bad input).
    pub fn eval(&self, values: &[f64]) -> f64 {
        match &self.compiled {
            Compiled::Constant(value) => *value,
            Compiled::Flat { flat, slots } => {
                let mut gathered = [0.0; 16];
                if slots.len() <= gathered.len() {
                    for (k, &slot) in slots.iter().enumerate() {
                        gathered[k] = values[slot];
                    }
                    evaluate(flat, &gathered[..slots.len()])
                } else {
                    let gathered: Vec<f64> = slots.iter().map(|&slot| values[slot]).collect();
                    evaluate(flat, &gathered)
                }
            }
        }
    }

    /// Whether the text uses no variable (then its value may be computed once).
    pub fn is_constant(&self) -> bool {
        !self.used.contains(&true)
    }

    /// Whether the text uses `variable` (false for a name that is not one of the variables).
    pub fn uses(&self, variable: &str) -> bool {
        self.variables
            .iter()
            .zip(&self.used)
            .any(|(name, &used)| used && name == variable)
    }

    /// The text as written in the case.
    pub fn text(&self) -> &str {
        &self.text
    }
}

/// exmex fails only when the count of values differs from its count of variables, which
/// [`Compiled::Flat`]'s `slots` rule out; NaN stands in for that impossible case.
fn evaluate(flat: &Flat, values: &[f64]) -> f64 {
    flat.eval(values).unwrap_or(f64::NAN)
}

fn compile(node: &Node, variables: &[&str], used: &[bool]) -> exmex::ExResult<Compiled> {
    let mut rewritten = String::new();
    node.write(&mut rewritten, variables);
    let flat = Flat::parse(&rewritten)?;
    if !used.contains(&true) {
        return Ok(Compiled::Constant(flat.eval(&[])?));
    }
    let slots = flat
        .var_names()
        .iter()
        // Each name exmex found was written from `variables`, so `position` finds it.
        .map(|name| variables.iter().position(|v| v == name).unwrap_or(0))
        .collect();
    Ok(Compiled::Flat {
        flat: Box::new(flat),
        slots,
    })
}

/// A case value that is a number or an expression, e.g. each entry of
/// `velocity = ["0.1*sin(2*pi*t)", 0.0]`.
#[derive(Deserialize, Serialize, Clone, Debug, PartialEq)]
#[serde(untagged)]
pub enum NumberOrExpr {
    Number(f64),
    Text(String),
}

impl NumberOrExpr {
    /// The value as an expression over `variables`; see [`Expr::parse`] for `key`.
    pub fn compile(&self, key: &str, variables: &[&str]) -> Result<Expr> {
        match self {
            NumberOrExpr::Number(value) => Ok(Expr::constant(*value, variables)),
            NumberOrExpr::Text(text) => Expr::parse(text, key, variables),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Tokens

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind<'a> {
    Number(f64),
    Name(&'a str),
    /// One of `+ - * / ^ ( ) ,`.
    Symbol(char),
    End,
}

#[derive(Clone, Copy, Debug)]
struct Token<'a> {
    kind: Kind<'a>,
    /// Byte offset of the token's first character in the text.
    at: usize,
    /// The token as written.
    written: &'a str,
}

fn tokenize(text: &str) -> std::result::Result<Vec<Token<'_>>, Problem> {
    let mut tokens = Vec::new();
    let mut at = 0;
    while let Some(c) = text[at..].chars().next() {
        let len = if c.is_whitespace() {
            c.len_utf8()
        } else {
            let token = token_at(text, at, c)?;
            let len = token.written.len();
            tokens.push(token);
            len
        };
        at += len;
    }
    tokens.push(Token {
        kind: Kind::End,
        at: text.len(),
        written: "",
    });
    Ok(tokens)
}

fn token_at(text: &str, at: usize, c: char) -> std::result::Result<Token<'_>, Problem> {
    let rest = &text[at..];
    let (kind, len) = if c.is_ascii_digit() || c == '.' {
        let len = number_len(rest);
        let written = &rest[..len];
        match written.parse::<f64>() {
            Ok(value) if value.is_finite() => (Kind::Number(value), len),
            Ok(_) => return Err(Problem::syntax(at, format!("`{written}` is too large"))),
            Err(_) => return Err(Problem::syntax(at, format!("unexpected `{written}`"))),
        }
    } else if c.is_ascii_alphabetic() || c == '_' {
        let len = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        (Kind::Name(&rest[..len]), len)
    } else if "+-*/^(),".contains(c) {
        (Kind::Symbol(c), 1)
    } else {
        return Err(Problem::syntax(at, format!("unexpected `{c}`")));
    };
    Ok(Token {
        kind,
        at,
        written: &rest[..len],
    })
}

/// Length of the number at the start of `rest`: digits, an optional fraction, an optional
/// exponent (taken only when digits follow the `e`, so `2e` is `2` then `e`).
fn number_len(rest: &str) -> usize {
    let bytes = rest.as_bytes();
    let digits = |from: usize| {
        from + bytes[from..]
            .iter()
            .take_while(|b| b.is_ascii_digit())
            .count()
    };
    let mut len = digits(0);
    if bytes.get(len) == Some(&b'.') {
        len = digits(len + 1);
    }
    if matches!(bytes.get(len), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(bytes.get(len + 1), Some(b'+' | b'-')));
        let end = digits(len + 1 + sign);
        if end > len + 1 + sign {
            len = end;
        }
    }
    len
}

// ---------------------------------------------------------------------------------------------
// Grammar:  sum := product (('+' | '-') product)*
//           product := signed (('*' | '/') signed)*
//           signed := ('+' | '-') signed | power
//           power := atom ('^' signed)?
//           atom := number | constant | variable | function '(' sum (',' sum)? ')' | '(' sum ')'

#[derive(Debug)]
enum Node {
    Number(f64),
    Variable(usize),
    Negate(Box<Node>),
    /// `+ - * / ^`.
    Operator(char, Box<Node>, Box<Node>),
    Call(&'static str, Vec<Node>),
}

impl Node {
    fn mark_used(&self, used: &mut [bool]) {
        match self {
            Node::Number(_) => {}
            Node::Variable(i) => used[*i] = true,
            Node::Negate(a) => a.mark_used(used),
            Node::Operator(_, a, b) => {
                a.mark_used(used);
                b.mark_used(used);
            }
            Node::Call(_, args) => args.iter().for_each(|a| a.mark_used(used)),
        }
    }

    /// Writes the node in exmex's syntax with every operand in parentheses, so that exmex's
    /// priorities decide nothing; variables are written `{name}`, exmex's quoting of names.
    fn write(&self, out: &mut String, variables: &[&str]) {
        let group = |out: &mut String, node: &Node| {
            out.push('(');
            node.write(out, variables);
            out.push(')');
        };
        match self {
            Node::Number(value) => {
                let _ = write!(out, "{value:?}");
            }
            Node::Variable(i) => {
                let _ = write!(out, "{{{}}}", variables[*i]);
            }
            Node::Negate(a) => {
                out.push('-');
                group(out, a);
            }
            Node::Operator(op, a, b) => {
                group(out, a);
                out.push(*op);
                group(out, b);
            }
            Node::Call(name, args) => match args.as_slice() {
                [a, b] => {
                    out.push('(');
                    group(out, a);
                    out.push_str(name);
                    group(out, b);
                    out.push(')');
                }
                _ => {
                    out.push_str(name);
                    args.iter().for_each(|a| group(out, a));
                }
            },
        }
    }
}

struct Parser<'t, 'a> {
    tokens: &'t [Token<'a>],
    next: usize,
    depth: usize,
    text: &'a str,
    variables: &'t [&'t str],
}

type Parsed<T> = std::result::Result<T, Problem>;

impl<'t, 'a> Parser<'t, 'a> {
    fn new(tokens: &'t [Token<'a>], text: &'a str, variables: &'t [&'t str]) -> Self {
        Parser {
            tokens,
            next: 0,
            depth: 0,
            text,
            variables,
        }
    }

    fn parse(mut self) -> Parsed<Node> {
        if self.peek().kind == Kind::End {
            return Err(Problem::syntax(0, "the expression is empty".into()));
        }
        let node = self.sum()?;
        match self.peek().kind {
            Kind::End => Ok(node),
            _ => Err(self.unexpected(self.next)),
        }
    }

    fn peek(&self) -> Token<'a> {
        self.tokens[self.next.min(self.tokens.len() - 1)]
    }

    fn take(&mut self) -> Token<'a> {
        let token = self.peek();
        self.next += 1;
        token
    }

    /// Takes the next token if it is `symbol`.
    fn eat(&mut self, symbol: char) -> bool {
        let found = self.peek().kind == Kind::Symbol(symbol);
        if found {
            self.next += 1;
        }
        found
    }

    fn sum(&mut self) -> Parsed<Node> {
        let mut node = self.product()?;
        while let Some(op) = self.eat_one_of(&['+', '-']) {
            node = Node::Operator(op, Box::new(node), Box::new(self.product()?));
        }
        Ok(node)
    }

    fn product(&mut self) -> Parsed<Node> {
        let mut node = self.signed()?;
        while let Some(op) = self.eat_one_of(&['*', '/']) {
            node = Node::Operator(op, Box::new(node), Box::new(self.signed()?));
        }
        Ok(node)
    }

    fn eat_one_of(&mut self, symbols: &[char]) -> Option<char> {
        symbols.iter().copied().find(|&s| self.eat(s))
    }

    fn signed(&mut self) -> Parsed<Node> {
        if self.eat('+') {
            return self.nested(Self::signed);
        }
        if self.eat('-') {
            return Ok(Node::Negate(Box::new(self.nested(Self::signed)?)));
        }
        self.power()
    }

    fn power(&mut self) -> Parsed<Node> {
        let base = self.atom()?;
        if !self.eat('^') {
            return Ok(base);
        }
        let exponent = self.nested(Self::signed)?;
        Ok(Node::Operator('^', Box::new(base), Box::new(exponent)))
    }

    /// Runs `rule` one level deeper, refusing to go past [`MAX_DEPTH`].
    fn nested(&mut self, rule: fn(&mut Self) -> Parsed<Node>) -> Parsed<Node> {
        if self.depth >= MAX_DEPTH {
            let at = self.peek().at;
            return Err(Problem::syntax(
                at,
                format!("nested deeper than {MAX_DEPTH}"),
            ));
        }
        self.depth += 1;
        let node = rule(self);
        self.depth -= 1;
        node
    }

    fn atom(&mut self) -> Parsed<Node> {
        let token = self.take();
        match token.kind {
            Kind::Number(value) => Ok(Node::Number(value)),
            Kind::Name(name) => self.name(token, name),
            Kind::Symbol('(') => {
                let node = self.nested(Self::sum)?;
                self.close(token)?;
                Ok(node)
            }
            _ => Err(self.unexpected(self.next - 1)),
        }
    }

    fn name(&mut self, token: Token<'a>, name: &str) -> Parsed<Node> {
        if let Some(i) = self.variables.iter().position(|v| *v == name) {
            return Ok(Node::Variable(i));
        }
        if let Some((_, value)) = CONSTANTS.iter().find(|(c, _)| *c == name) {
            return Ok(Node::Number(*value));
        }
        let calls_it = self.peek().kind == Kind::Symbol('(');
        match function(name) {
            Some((function, arity)) if calls_it => self.call(function, arity),
            Some(_) => Err(Problem::syntax(
                token.at,
                format!("`{name}` is a function: write {name}(...)"),
            )),
            None if calls_it => Err(Problem::UnknownFunction(token.at, name.to_string())),
            None => Err(Problem::UnknownVariable(token.at, name.to_string())),
        }
    }

    /// The arguments of a call to `function`, from its `(`.
    fn call(&mut self, function: &'static str, arity: usize) -> Parsed<Node> {
        let open = self.take();
        let mut args = vec![self.nested(Self::sum)?];
        while args.len() < arity {
            let token = self.peek();
            if !self.eat(',') {
                return Err(Problem::syntax(
                    token.at,
                    format!("{}; `{function}` takes {arity} arguments", describe(token)),
                ));
            }
            args.push(self.nested(Self::sum)?);
        }
        let token = self.peek();
        if token.kind == Kind::Symbol(',') {
            let count = if arity == 1 {
                "one argument"
            } else {
                "two arguments"
            };
            return Err(Problem::syntax(
                token.at,
                format!("unexpected `,`; `{function}` takes {count}"),
            ));
        }
        self.close(open)?;
        Ok(Node::Call(function, args))
    }

    /// Takes the `)` that closes `open`.
    fn close(&mut self, open: Token<'a>) -> Parsed<()> {
        let token = self.peek();
        if self.eat(')') {
            return Ok(());
        }
        let column = column(self.text, open.at);
        Err(Problem::syntax(
            token.at,
            format!(
                "{}, expected `)` to close the `(` at column {column}",
                describe(token)
            ),
        ))
    }

    /// The token at `index` does not fit; a second operand right after one gets a hint
    /// (except a number after a number, which is rather a malformed number such as `1.2.3`).
    fn unexpected(&self, index: usize) -> Problem {
        let token = self.tokens[index];
        let previous = index.checked_sub(1).map(|i| self.tokens[i].kind);
        let operand_ends = matches!(
            previous,
            Some(Kind::Number(_) | Kind::Name(_) | Kind::Symbol(')'))
        );
        let operand_starts = matches!(
            token.kind,
            Kind::Number(_) | Kind::Name(_) | Kind::Symbol('(')
        );
        let two_numbers = matches!(
            (previous, token.kind),
            (Some(Kind::Number(_)), Kind::Number(_))
        );
        let hint = if operand_ends && operand_starts && !two_numbers {
            " (a missing `*`?)"
        } else {
            ""
        };
        Problem::syntax(token.at, format!("{}{hint}", describe(token)))
    }
}

fn describe(token: Token<'_>) -> String {
    match token.kind {
        Kind::End => "unexpected end of expression".into(),
        _ => format!("unexpected `{}`", token.written),
    }
}
/// The name exmex knows `name` by, with the count of its arguments.
fn function(name: &str) -> Option<(&'static str, usize)> {
    let unary = UNARY.iter().find(|f| **f == name);
    let binary = BINARY.iter().find(|f| **f == name);
    unary.map(|f| (*f, 1)).or(binary.map(|f| (*f, 2)))
}

/// 1-based column of byte offset `at`, counted in characters.
fn column(text: &str, at: usize) -> usize {
    text[..at].chars().count() + 1
}

/// The first thing wrong with a text, at a byte offset.
#[derive(Debug)]
enum Problem {
    Syntax(usize, String),
    UnknownVariable(usize, String),
    UnknownFunction(usize, String),
}

impl Problem {
    fn syntax(at: usize, what: String) -> Problem {
        Problem::Syntax(at, what)
    }

    fn message(&self, text: &str, key: &str, variables: &[&str]) -> String {
        let head = format!("{key} = {text:?}");
        match self {
            Problem::Syntax(at, what) => {
                format!(
                    "{head}: cannot parse at column {}: {what}",
                    column(text, *at)
                )
            }
            Problem::UnknownVariable(at, name) => format!(
                "{head}: unknown variable `{name}` at column {}; {}",
                column(text, *at),
                known_variables(variables)
            ),
            Problem::UnknownFunction(at, name) => format!(
                "{head}: unknown function `{name}` at column {}; the functions are {}, {}",
                column(text, *at),
                UNARY.join(", "),
                BINARY.join(", ")
            ),
        }
    }
}

fn known_variables(variables: &[&str]) -> String {
    match variables {
        [] => "no variable is allowed here (only the constants pi, e)".into(),
        [one] => format!("the only variable is {one} (and constants pi, e)"),
        _ => format!(
            "the variables are {} (and constants pi, e)",
            variables.join(", ")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XYZT: &[&str] = &["x", "y", "z", "t"];

    fn value(text: &str, values: &[f64]) -> f64 {
        Expr::parse(text, "k", XYZT).unwrap().eval(values)
    }

    fn constant(text: &str) -> f64 {
        value(text, &[0.0; 4])
    }

    fn error(text: &str, variables: &[&str]) -> String {
        Expr::parse(text, "initial.pressure", variables)
            .unwrap_err()
            .to_string()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn the_taylor_green_velocity_and_pressure_take_their_values() {
        let pi = std::f64::consts::PI;
        let (x, y) = (0.1, 0.35);
        let u = value("-cos(2*pi*x)*sin(2*pi*y)", &[x, y, 0.0, 0.0]);
        let v = value("sin(2*pi*x)*cos(2*pi*y)", &[x, y, 0.0, 0.0]);
        let p = value("-0.25*(cos(4*pi*x) + cos(4*pi*y))", &[x, y, 0.0, 0.0]);
        assert!(close(u, -(2.0 * pi * x).cos() * (2.0 * pi * y).sin()));
        assert!(close(v, (2.0 * pi * x).sin() * (2.0 * pi * y).cos()));
        assert!(close(
            p,
            -0.25 * ((4.0 * pi * x).cos() + (4.0 * pi * y).cos())
        ));
        assert_eq!(value("300 + 10*y", &[0.0, 2.0, 0.0, 0.0]), 320.0);
    }

    #[test]
    fn functions_take_their_values() {
        let cases = [
            ("tan(0.3) + atan(0.3)", 0.3f64.tan() + 0.3f64.atan()),
            ("asin(0.5) + acos(0.5)", std::f64::consts::FRAC_PI_2),
            (
                "sinh(1) - cosh(1) + tanh(2)",
                1f64.sinh() - 1f64.cosh() + 2f64.tanh(),
            ),
            (
                "exp(ln(3)) + log(e) + log10(1000) + log2(8)",
                3.0 + 1.0 + 3.0 + 3.0,
            ),
            ("sqrt(16) + abs(-2) + cbrt(27)", 4.0 + 2.0 + 3.0),
            (
                "floor(-1.5) + ceil(1.2) + round(2.5) + trunc(-2.7)",
                -2.0 + 2.0 + 3.0 - 2.0,
            ),
            ("fract(2.25) + signum(-3)", 0.25 - 1.0),
            ("atan2(1, -1)", 1f64.atan2(-1.0)),
            ("min(3, 2) + max(-1, -4) + min(1 + 1, 3*2)", 2.0 - 1.0 + 2.0),
            ("pi + e", std::f64::consts::PI + std::f64::consts::E),
            (
                "1e-3 + 2.5E+2 + .5 + 5. + 2e1",
                0.001 + 250.0 + 0.5 + 5.0 + 20.0,
            ),
        ];
        for (text, expected) in cases {
            assert!(
                close(constant(text), expected),
                "{text}: {}",
                constant(text)
            );
        }
    }

    #[test]
    fn powers_bind_tighter_than_a_sign_and_group_right_to_left() {
        assert_eq!(constant("-2^2"), -4.0);
        assert_eq!(constant("2^3^2"), 512.0);
        assert_eq!(constant("(2^3)^2"), 64.0);
        assert_eq!(constant("(-2)^2"), 4.0);
        assert_eq!(constant("2^-1"), 0.5);
        assert_eq!(constant("2*3^2"), 18.0);
        assert_eq!(value("exp(-x^2)", &[2.0, 0.0, 0.0, 0.0]), (-4f64).exp());
        assert_eq!(constant("sin(0)^2 + 3"), 3.0);
    }

    #[test]
    fn the_four_operations_are_left_to_right() {
        assert_eq!(constant("8/2/2"), 2.0);
        assert_eq!(constant("8/2*2"), 8.0);
        assert_eq!(constant("8-2-2"), 4.0);
        assert_eq!(constant("1-2+3"), 2.0);
        assert_eq!(constant("2 - -3 * +2"), 8.0);
        assert_eq!(constant("--1"), 1.0);
    }

    #[test]
    fn variables_are_read_in_the_callers_order() {
        let e = Expr::parse("t + 10*z + 100*y + 1000*x", "k", &["t", "z", "y", "x"]).unwrap();
        assert_eq!(e.eval(&[1.0, 2.0, 3.0, 4.0]), 1.0 + 20.0 + 300.0 + 4000.0);
        let e = Expr::parse("a - b", "k", &["b", "a"]).unwrap();
        assert_eq!(e.eval(&[1.0, 5.0]), 4.0);
        let e = Expr::parse("y", "k", XYZT).unwrap();
        assert_eq!(e.eval(&[1.0, 2.0, 3.0, 4.0]), 2.0);
    }

    #[test]
    fn constancy_and_use_follow_the_text() {
        let e = Expr::parse("2*pi + e", "k", XYZT).unwrap();
        assert!(e.is_constant());
        assert!(!e.uses("x") && !e.uses("t") && !e.uses("pi"));
        let e = Expr::parse("0.1*sin(2*pi*t)", "body.velocity[0]", XYZT).unwrap();
        assert!(!e.is_constant());
        assert!(e.uses("t") && !e.uses("x") && !e.uses("q"));
        assert_eq!(e.text(), "0.1*sin(2*pi*t)");
        let e = Expr::parse("0*x", "k", XYZT).unwrap();
        assert!(!e.is_constant() && e.uses("x"));
        let e = Expr::parse("1", "k", &[]).unwrap();
        assert!(e.is_constant());
        assert_eq!(e.eval(&[]), 1.0);
    }

    #[test]
    fn not_finite_values_are_returned_as_they_are() {
        assert!(constant("sqrt(-1)").is_nan());
        assert_eq!(value("1/x", &[0.0; 4]), f64::INFINITY);
    }

    #[test]
    fn an_unknown_variable_is_named_with_its_column() {
        assert_eq!(
            error("-0.25*(cos(4*pi*x) + cos(4*pi*q))", XYZT),
            "initial.pressure = \"-0.25*(cos(4*pi*x) + cos(4*pi*q))\": unknown variable `q` at \
             column 31; the variables are x, y, z, t (and constants pi, e)"
        );
        assert_eq!(
            error("sin(x)", &["t"]),
            "initial.pressure = \"sin(x)\": unknown variable `x` at column 5; the only variable \
             is t (and constants pi, e)"
        );
        assert!(error("x", &[]).ends_with(
            "unknown variable `x` at column 1; no variable is allowed here (only the constants pi, e)"
        ));
        assert!(error("2*PI", XYZT).contains("unknown variable `PI` at column 3"));
    }

    #[test]
    fn an_unknown_function_is_named_with_its_column() {
        let message = error("1 + cosh2(x)", XYZT);
        assert!(
            message.starts_with(
                "initial.pressure = \"1 + cosh2(x)\": unknown function `cosh2` at column 5; \
                 the functions are sin, cos, tan,"
            ),
            "{message}"
        );
        assert!(
            message.ends_with("trunc, fract, atan2, min, max"),
            "{message}"
        );
        assert!(error("x(2)", &["y"]).contains("unknown function `x` at column 1"));
    }

    #[test]
    fn a_syntax_error_gives_its_column() {
        let cases = [
            ("sin(x))", "cannot parse at column 7: unexpected `)`"),
            ("1 +* 2", "cannot parse at column 4: unexpected `*`"),
            (
                "3x",
                "cannot parse at column 2: unexpected `x` (a missing `*`?)",
            ),
            (
                "x (y)",
                "cannot parse at column 3: unexpected `(` (a missing `*`?)",
            ),
            (
                "2 * ",
                "cannot parse at column 5: unexpected end of expression",
            ),
            ("", "cannot parse at column 1: the expression is empty"),
            ("   ", "cannot parse at column 1: the expression is empty"),
            (
                "(1 + (2*x)",
                "cannot parse at column 11: unexpected end of expression, expected `)` to close \
                 the `(` at column 1",
            ),
            ("x # y", "cannot parse at column 3: unexpected `#`"),
            ("π*x", "cannot parse at column 1: unexpected `π`"),
            ("x ** 2", "cannot parse at column 4: unexpected `*`"),
            ("1.2.3", "cannot parse at column 4: unexpected `.3`"),
            (".", "cannot parse at column 1: unexpected `.`"),
            ("1e999", "cannot parse at column 1: `1e999` is too large"),
            (
                "sin + 1",
                "cannot parse at column 1: `sin` is a function: write sin(...)",
            ),
            (
                "sin(1, 2)",
                "cannot parse at column 6: unexpected `,`; `sin` takes one argument",
            ),
            (
                "atan2(y)",
                "cannot parse at column 8: unexpected `)`; `atan2` takes 2 arguments",
            ),
            (
                "max(1, 2, 3)",
                "cannot parse at column 9: unexpected `,`; `max` takes two arguments",
            ),
            ("sin()", "cannot parse at column 5: unexpected `)`"),
            ("1, 2", "cannot parse at column 2: unexpected `,`"),
        ];
        for (text, expected) in cases {
            let message = error(text, XYZT);
            let head = format!("initial.pressure = {text:?}: ");
            assert_eq!(message, format!("{head}{expected}"), "{text}");
        }
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let deep = format!("{}1{}", "(".repeat(1000), ")".repeat(1000));
        assert!(error(&deep, XYZT).contains("nested deeper than 64"));
        let minus = format!("{}1", "-".repeat(1000));
        assert!(error(&minus, XYZT).contains("nested deeper than 64"));
        let fine = format!("{}x{}", "(".repeat(30), ")".repeat(30));
        assert_eq!(value(&fine, &[3.0, 0.0, 0.0, 0.0]), 3.0);
    }

    #[derive(Deserialize)]
    struct Wall {
        velocity: Vec<NumberOrExpr>,
        pressure: NumberOrExpr,
    }

    #[test]
    fn numbers_or_expressions_deserialise_from_toml() {
        let wall: Wall =
            toml::from_str("velocity = [\"0.1*sin(2*pi*t)\", 0.0, 2]\npressure = 1.5e5").unwrap();
        assert_eq!(
            wall.velocity,
            [
                NumberOrExpr::Text("0.1*sin(2*pi*t)".into()),
                NumberOrExpr::Number(0.0),
                NumberOrExpr::Number(2.0),
            ]
        );
        assert_eq!(wall.pressure, NumberOrExpr::Number(1.5e5));
        let u = wall.velocity[0]
            .compile("body.velocity[0]", &["t"])
            .unwrap();
        assert!(close(u.eval(&[0.25]), 0.1));
        let v = wall.velocity[2]
            .compile("body.velocity[2]", &["t"])
            .unwrap();
        assert!(v.is_constant() && !v.uses("t"));
        assert_eq!((v.eval(&[7.0]), v.text()), (2.0, "2"));
        let bad = NumberOrExpr::Text("sin(s)".into()).compile("body.velocity[1]", &["t"]);
        assert!(
            bad.unwrap_err()
                .to_string()
                .starts_with("body.velocity[1] = \"sin(s)\": unknown variable `s` at column 5")
        );
        assert!(toml::from_str::<Wall>("velocity = [true]\npressure = 1").is_err());
    }

    #[test]
    fn an_expression_can_be_shared_between_threads() {
        fn shareable<T: Clone + std::fmt::Debug + Send + Sync>() {}
        shareable::<Expr>();
        shareable::<NumberOrExpr>();
    }
}
