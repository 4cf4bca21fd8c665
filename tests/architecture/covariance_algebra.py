#!/usr/bin/env python3
"""Fails when a scenario folder or models/ does linear covariance algebra of its own.

lincov/engine is the one place where a covariance is propagated, updated by an observation (the
Kalman gain, the Joseph form) or mapped (covariance_events.h, joint_covariance.h,
covariance_map.h). Every other .h/.cc under lincov/ and models/ calls those functions. This
checker reads each such file with its comments and string literals blanked out and reports, as
FILE:LINE: WHAT, each

  congruence   A * M * A.transpose() or A.transpose() * M * A, for any operand names (member
               chains, (*p), p->transpose() included) and any number of middle factors: a
               propagation Phi P Phi^T, a map J W J^T, a frame rotation R C R^T, K R K^T;
  Joseph       (I - K H): the identity minus a product (not an outer product u u^T), or an
               identifier containing "Joseph" that lincov/engine's headers do not declare;
  gain         .inverse(), or a solve of an LLT / LDLT / LU / QR factorization, in a statement
               that names H or P (P H^T (H P H^T + R)^-1); a scalar gain "X.transpose() /";
               a scalar innovation variance "H.dot(...) +".

Files may be excepted only below (EXCEPTIONS), each with its reason. Usage:
  covariance_algebra.py SOURCE_ROOT      runs the self-test, then checks SOURCE_ROOT
  covariance_algebra.py --self-test      the self-test alone
"""
import os
import re
import sys
import tempfile

SCANNED = ["lincov", "models"]
ENGINE = "lincov/engine"

# File -> why it may keep covariance algebra of its own.
EXCEPTIONS = {
    "lincov/lunar_return/validation.cc":
        "the whole-flight Monte Carlo's onboard filter (its own gain, Joseph update and "
        "propagation): an independent check of the engine, so it shares no algebra with it",
    "lincov/circumlunar/circumlunar_monte_carlo.cc":
        "the circumlunar Monte Carlo's onboard EKF (its own gain and Joseph update): an "
        "independent check of the linear analysis",
}
# (File, finding) -> why that one finding is not the engine's business.
FINDING_EXCEPTIONS = {
    ("models/mechanization.cc", "congruence A M A^T with A = V"):
        "the mechanization error model of seed 001 App. B builds E[u u^T] = V diag(E[u_i^2]) V^T "
        "in the eigenframe V of C_d: a model of an error covariance, not a propagation, gain or "
        "Joseph step; models/ lies below lincov/engine and cannot call RotateCovariance",
}

# An operand: a name or member chain, each link optionally a call without arguments
# (sp.phi, leg.estimate.phi, eig.eigenvectors(), last.psi_star->...).
LINK = r"\b[A-Za-z_]\w*+(?:\(\))?"
CHAIN = rf"(?:{LINK}(?:\.|->))*{LINK}"
TRANSPOSED = re.compile(rf"(?<![\w.>])(?:\(\s*\*\s*)?({CHAIN})\s*\)?\s*(?:\.|->)transpose\(\)")
IDENTITY_MINUS_PRODUCT = re.compile(
    rf"(?:\bI\b|Identity\(\))\s*-\s*({CHAIN})\s*\*\s*({CHAIN})(?![\w(.]|->)")
SOLVE = re.compile(
    r"\.(?:llt|ldlt|lu|partialPivLu|fullPivLu|householderQr|colPivHouseholderQr)\(\)\s*\.solve\("
    r"|\b\w*(?:llt|ldlt|LLT|LDLT)\w*\s*\.solve\(")
INVERSE = re.compile(r"\.inverse\(\)")
H_OR_P = re.compile(r"(?<![\w])[HP](?:_\w*|\d*)\b")
SCALAR_GAIN = re.compile(r"(?<![\w])H\w*\s*(?:\.|->)transpose\(\)\s*/")
INNOVATION = re.compile(rf"(?<![\w])(?:{LINK}(?:\.|->))*H\w*\s*\.dot\(")
JOSEPH = re.compile(r"\b\w*Joseph\w*\b")


COMMENT_OR_LITERAL = re.compile(
    r"//[^\n]*|/\*.*?\*/|\"(?:\\.|[^\"\\\n])*\"|'(?:\\.|[^'\\\n])*'", re.S)


def blank_comments_and_strings(text):
    """text with comments and string/char literals replaced by spaces (newlines and offsets
    kept, so that a finding's line is its line in the file)."""
    return COMMENT_OR_LITERAL.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)


def statement_bounds(code, pos):
    """[start, end) of the statement around pos: between ; { } (a for header is split too)."""
    start = max(code.rfind(ch, 0, pos) for ch in ";{}") + 1
    ends = [code.find(ch, pos) for ch in ";{}"]
    ends = [e for e in ends if e >= 0]
    return start, (min(ends) if ends else len(code))


def top_level_simple(mid):
    """Whether mid is a product of factors: no +, binary -, comma, = or ? outside parentheses."""
    depth = 0
    for k, ch in enumerate(mid):
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif depth == 0 and (ch in "+,=?" or (ch == "-" and mid[k + 1:k + 2] != ">")):
            return False
    return depth == 0 and mid.strip() != ""


def congruences(code):
    """(position, text) of each A * M * A^T and A^T * M * A."""
    found = []
    if "transpose()" not in code:
        return found
    for m in TRANSPOSED.finditer(code):
        a = re.escape(m.group(1))
        start, end = statement_bounds(code, m.start())
        # A * mid * A.transpose(), ending at this transpose: each earlier "A *" of the
        # statement, nearest first, with a product of factors between.
        head = code[start:m.start()].rstrip()
        left = re.compile(rf"(?<![\w.>])(?:\((?:\s*\*)?\s*)?(?P<a>{a})\s*\)?\s*\*")
        starts = [lm for lm in left.finditer(head)] if head.endswith("*") else []
        hit = next((lm for lm in reversed(starts)
                    if lm.end() < len(head) and top_level_simple(head[lm.end():len(head) - 1])),
                   None)
        if hit is not None:
            found.append((start + hit.start("a"), f"congruence A M A^T with A = {m.group(1)}"))
        else:
            # A.transpose() * mid * A (information form).
            right = re.compile(rf"^\s*\*(?P<mid>.+?)\*\s*(?:\((?:\s*\*)?\s*)?{a}\s*\)?(?![\w.(]|->)",
                               re.S)
            rm = right.match(code[m.end():end])
            if rm and top_level_simple(rm.group("mid")):
                found.append((m.start(), f"congruence A^T M A with A = {m.group(1)}"))
    return found


def violations(rel_path, text, engine_names):
    """The covariance algebra of one file, as "FILE:LINE: what" messages."""
    code = blank_comments_and_strings(text)
    hits = congruences(code)
    for m in IDENTITY_MINUS_PRODUCT.finditer(code):
        if m.group(2).endswith("transpose()"):
            continue  # a projection I - u u^T
        hits.append((m.start(), f"Joseph factor (I - K H): I - {m.group(1)} * {m.group(2)}"))
    for pattern, what in ((INVERSE, "gain: .inverse() next to H/P"),
                          (SOLVE, "gain: a factorization's solve next to H/P")):
        for m in pattern.finditer(code):
            start, end = statement_bounds(code, m.start())
            if H_OR_P.search(code[start:end]):
                hits.append((m.start(), what))
    for m in SCALAR_GAIN.finditer(code):
        hits.append((m.start(), "scalar gain: X^T / (...)"))
    for m in INNOVATION.finditer(code):
        start, end = statement_bounds(code, m.start())
        tail = code[m.end():end]
        depth, k = 1, 0
        while k < len(tail) and depth > 0:
            depth += {"(": 1, ")": -1}.get(tail[k], 0)
            k += 1
        if re.match(r"\s*\+", tail[k:]):
            hits.append((m.start(), "innovation variance H.dot(P H^T) + R"))
    for m in JOSEPH.finditer(code):
        if m.group(0) not in engine_names:
            hits.append((m.start(), f"Joseph code of its own: {m.group(0)}"))
    return [f"{rel_path}:{code.count(chr(10), 0, p) + 1}: {what}" for p, what in sorted(hits)]


def engine_joseph_names(root):
    """The Joseph identifiers lincov/engine's headers declare (callers may use those)."""
    names = set()
    engine = os.path.join(root, ENGINE)
    for name in sorted(os.listdir(engine)) if os.path.isdir(engine) else []:
        if name.endswith(".h"):
            with open(os.path.join(engine, name), encoding="utf-8") as fh:
                names |= set(JOSEPH.findall(blank_comments_and_strings(fh.read())))
    return names


def scan(root):
    """(violations, excepted files that were found clean) under root."""
    engine_names = engine_joseph_names(root)
    found, clean_exceptions = [], []
    for top in SCANNED:
        for dirpath, dirs, files in os.walk(os.path.join(root, top)):
            dirs.sort()
            rel_dir = os.path.relpath(dirpath, root).replace(os.sep, "/")
            if rel_dir == ENGINE or rel_dir.startswith(ENGINE + "/"):
                continue
            for name in sorted(files):
                if not name.endswith((".h", ".cc", ".cpp")):
                    continue
                rel = f"{rel_dir}/{name}"
                with open(os.path.join(dirpath, name), encoding="utf-8") as fh:
                    v = violations(rel, fh.read(), engine_names)
                for key in FINDING_EXCEPTIONS:
                    if key[0] == rel:
                        kept = [f for f in v if not f.endswith(": " + key[1])]
                        if len(kept) == len(v):
                            clean_exceptions.append(f"{rel}: {key[1]}")
                        v = kept
                if rel in EXCEPTIONS:
                    if not v:
                        clean_exceptions.append(rel)
                    continue
                found += v
    return found, clean_exceptions


# Each must be found (the line of the finding given), in a file under lincov/<scenario>/.
BAD = {
    "propagation": ("P = Symmetrize(sp.phi * P * sp.phi.transpose());", 1),
    "deref": ("z += (*cr.psi_star) * cr.E.matrix * cr.psi_star->transpose();", 1),
    "two lines": ("const Matrix6d w =\n    phi_v * wv\n    * phi_v.transpose();", 2),
    "Joseph": ("const Matrix6d I_KH = Matrix6d::Identity() - K * m.H;", 1),
    "Joseph bare I": ("P = (I - K * H) * P;", 1),
    "Joseph sum": ("P = I_KH * P * I_KH.transpose() + K * R * K.transpose();", 1),
    "inverse": ("const Matrix63d K = P * H.transpose() * (H * P * H.transpose() + R).inverse();", 1),
    "llt": ("K = (H * P * H.transpose() + R).llt().solve(H * P).transpose();", 1),
    "ldlt": ("K = innovation.ldlt().solve(m.H * Pf).transpose();", 1),
    "scalar": ("const Vector6d K = P * m.H.transpose() / (m.H.dot(P * m.H.transpose()) + v);", 1),
    "score": ("const double s = ph.squaredNorm() / (m.H.dot(ph) + m.sigma * m.sigma);", 1),
    "between comments": ("/* a */ P = phi * P * phi.transpose(); /* b */", 1),
    "later": ("w = K * x + K * R * K.transpose();", 1),
    "helper": ("void JosephUpdate(Matrix6d* P);", 1),
    "information": ("info += H.transpose() * r_inv * H;", 1),
    "rotation": ("m = R * local.asDiagonal() * R.transpose();", 1),
}
GOOD = [
    "const Matrix3d M = dv * dv.transpose() + C;",
    "const Matrix3d proj = Matrix3d::Identity() - out.u * out.u.transpose();",
    "*gradient = -gm / r3 * (Matrix3d::Identity() - 3.0 / r2 * r * r.transpose());",
    "Sigma = 0.5 * (Sigma + Sigma.transpose());",
    "const Vector6d K = ObserveJosephScalar(m.H, var, &P);",
    "// P = phi * P * phi.transpose(), the engine's PropagateCovariance; JosephOfOurOwn",
    'const char* s = "K = P * H.transpose() / (x)";',
    "return lu.inverse();",
    "const Eigen::VectorXd coef = a.colPivHouseholderQr().solve(b);",
    "const double innovation = z - m.H.dot(dx);",
    "return s2 * (c * d * d.transpose() + e * p * p.transpose());",
    "const Matrix3d c = sum * sum.transpose() / (n - 1.0);",
]


def self_test():
    """Each kind of covariance algebra is found, at its line, by the whole scan of a tree; the
    good lines and the excepted file are not (a check that cannot fail is none)."""
    ok = True
    engine_h = "Vector6d ObserveJosephScalar(const RowVector6d& H, double v, Matrix6d* P);\n"
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, ENGINE))
        os.makedirs(os.path.join(root, "lincov/circumlunar"))
        os.makedirs(os.path.join(root, "models"))
        with open(os.path.join(root, ENGINE, "covariance_events.h"), "w") as fh:
            fh.write(engine_h + "void F(Matrix6d* P) { *P = phi * *P * phi.transpose(); }\n")
        for i, (label, (line, _)) in enumerate(BAD.items()):
            with open(os.path.join(root, "lincov/circumlunar", f"bad{i}.cc"), "w") as fh:
                fh.write(f"// {label}\nvoid F() {{\n{line}\n}}\n")
        with open(os.path.join(root, "models", "good.cc"), "w") as fh:
            fh.write("void F() {\n" + "\n".join(GOOD) + "\n}\n")
        excepted = next(iter(EXCEPTIONS))
        os.makedirs(os.path.join(root, os.path.dirname(excepted)), exist_ok=True)
        with open(os.path.join(root, excepted), "w") as fh:
            fh.write(BAD["propagation"][0] + "\n")
        found, _ = scan(root)
    for i, (label, (_, line)) in enumerate(BAD.items()):
        where = f"lincov/circumlunar/bad{i}.cc:{line + 2}:"
        if not any(f.startswith(where) for f in found):
            print(f"self-test: {label} not found at {where}: {found}")
            ok = False
    for f in found:
        if not f.startswith("lincov/circumlunar/bad"):
            print(f"self-test: false finding {f}")
            ok = False
    print("self-test", "passed" if ok else "FAILED")
    return ok


def main():
    if not self_test():
        return 1
    if sys.argv[1:] == ["--self-test"]:
        return 0
    found, clean = scan(sys.argv[1])
    for v in found:
        print(v)
    for rel in clean:
        print(f"{rel}: excepted but not found (no longer there): remove it from the exceptions")
    for rel in EXCEPTIONS:
        if not os.path.isfile(os.path.join(sys.argv[1], rel)):
            print(f"{rel}: excepted but not found: remove it from EXCEPTIONS")
            clean.append(rel)
    print(f"{len(found)} covariance operation(s) outside {ENGINE}")
    return 1 if found or clean else 0


if __name__ == "__main__":
    sys.exit(main())
