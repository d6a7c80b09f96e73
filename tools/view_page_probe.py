#!/usr/bin/env python3
"""Opens a vtmotion view page in headless Chromium and reads back what the page computed.

usage: tools/view_page_probe.py PAGE.html OUT.json [--frames 0,10,50] [--screenshot S.png] [--frame F]
                                [--states J1,J2] [--hover MOTION:JOINT] [--select MOTION:JOINT] [--play-seconds S] [--chromium PATH] [--timeout S]
                                [--size 1280x720] [--eval EXPR]

Talks to Chromium over the DevTools protocol on a pipe (--remote-debugging-pipe: JSON messages ending
in a NUL byte on file descriptors 3 and 4), so it needs only the Python standard library. Writes OUT.json:
  {"ready": bool, "error": str|null, "console_errors": [...], "motions": [...],
   "frames": {"F": [[name, x, y, z], ...] per motion}, "states": {"F": {motion: {joint: state}}},
   "angles": {...}, "contacts": {...}, "stats": {...}, "panel": str, "load_ms": float}
Exit code 0 when the page started and logged no error, 1 otherwise (OUT.json is written in both cases),
2 for bad usage, 3 when Chromium cannot be started.
"""
import argparse
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time


class Browser:
    def __init__(self, chromium, size, user_dir):
        w, h = size
        args = [chromium, "--headless=new", "--remote-debugging-pipe", "--no-sandbox", "--no-first-run",
                "--no-default-browser-check", "--disable-extensions", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--mute-audio", "--hide-scrollbars",
                "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--ignore-gpu-blocklist",
                "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
                "--allow-file-access-from-files", "--user-data-dir=" + user_dir, "--window-size=%d,%d" % (w, h),
                "about:blank"]
        to_chrome_r, self.to_chrome = os.pipe()
        self.from_chrome, from_chrome_w = os.pipe()
        # Chromium reads commands on fd 3 and writes replies on fd 4.
        def setup():  # in the child: the pipe ends become fds 3 and 4 (copied high first, so neither clobbers the other)
            import fcntl
            r = fcntl.fcntl(to_chrome_r, fcntl.F_DUPFD, 10)
            w = fcntl.fcntl(from_chrome_w, fcntl.F_DUPFD, 10)
            os.dup2(r, 3)
            os.dup2(w, 4)
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, preexec_fn=setup, close_fds=False)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self.buf = b""
        self.next_id = 0
        self.events = []

    def send(self, method, params=None, session=None, timeout=60):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            m = self.read(deadline)
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError("%s: %s" % (method, m["error"]))
                return m.get("result", {})
            self.events.append(m)

    def read(self, deadline):
        import select
        while b"\0" not in self.buf:
            left = deadline - time.time()
            if left <= 0:
                raise TimeoutError("no reply from Chromium")
            r, _, _ = select.select([self.from_chrome], [], [], left)
            if not r:
                continue
            chunk = os.read(self.from_chrome, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the pipe: " + self.proc.stderr.read().decode(errors="replace")[-2000:])
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def pump(self, seconds):
        end = time.time() + seconds
        try:
            while True:
                self.events.append(self.read(end))
        except TimeoutError:
            pass

    def close(self):
        try:
            self.send("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def console_errors(events):
    out = []
    for e in events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            out.append(" ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", [])))
        elif m == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            out.append((d.get("exception", {}) or {}).get("description") or d.get("text", "exception"))
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            out.append(p["entry"].get("text", ""))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("page")
    ap.add_argument("out")
    ap.add_argument("--frames", default="0")
    ap.add_argument("--screenshot")
    ap.add_argument("--frame", type=int, help="frame shown in the screenshot")
    ap.add_argument("--hover", help="MOTION:JOINT to move the mouse onto (a real input event) before --select")
    ap.add_argument("--select", help="MOTION:JOINT to select (click) before the screenshot")
    ap.add_argument("--states", default="", help="joints whose state is read at each frame, comma-separated")
    ap.add_argument("--play-seconds", type=float, default=0.0, help="play this long, then read the frame timer")
    ap.add_argument("--chromium", default=os.environ.get("VTMOTION_CHROMIUM", ""))
    ap.add_argument("--timeout", type=float, default=90.0)
    ap.add_argument("--eval", help="a JavaScript expression evaluated once ready (after --frames); its value goes to \"eval\"")
    ap.add_argument("--size", default="1280x720")
    a = ap.parse_args()
    chromium = a.chromium or shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
    if not chromium:
        print("view_page_probe: Chromium not found", file=sys.stderr)
        return 3
    size = tuple(int(x) for x in a.size.split("x"))
    frames = [int(x) for x in a.frames.split(",") if x != ""]
    result = {"ready": False, "error": None, "console_errors": []}
    with tempfile.TemporaryDirectory(prefix="vtmotion-chromium-") as user_dir:
        try:
            b = Browser(chromium, size, user_dir)
        except OSError as e:
            print("view_page_probe: cannot start %s: %s" % (chromium, e), file=sys.stderr)
            return 3
        try:
            targets = b.send("Target.getTargets")["targetInfos"]
            page = next(t for t in targets if t["type"] == "page")
            s = b.send("Target.attachToTarget", {"targetId": page["targetId"], "flatten": True})["sessionId"]
            for m in ("Runtime.enable", "Log.enable", "Page.enable"):
                b.send(m, session=s)
            b.send("Emulation.setDeviceMetricsOverride",
                   {"width": size[0], "height": size[1], "deviceScaleFactor": 1, "mobile": False}, session=s)
            url = "file://" + os.path.abspath(a.page)
            t_nav = time.time()
            b.send("Page.navigate", {"url": url}, session=s)

            def ev(expr, timeout=60):
                r = b.send("Runtime.evaluate", {"expression": expr, "returnByValue": True, "awaitPromise": True},
                           session=s, timeout=timeout)
                if "exceptionDetails" in r:
                    raise RuntimeError("page: " + json.dumps(r["exceptionDetails"])[:2000])
                return r["result"].get("value")

            deadline = time.time() + a.timeout
            while time.time() < deadline:
                try:
                    st = ev("window.vtmotionView ? [window.vtmotionView.ready, window.vtmotionView.error] : [false, null]")
                except RuntimeError:
                    st = [False, None]
                if st and (st[0] or st[1]):
                    break
                b.pump(0.05)
            result["load_ms"] = (time.time() - t_nav) * 1000.0
            result["ready"], result["error"] = bool(st and st[0]), st[1] if st else None
            if result["ready"]:
                result["motions"] = ev("vtmotionView.motions")
                result["three_revision"] = ev("vtmotionView.threeRevision")
                b.pump(0.5)  # a few frames played
                result["stats_start"] = ev("vtmotionView.stats()")
                result["timings"] = ev("vtmotionView.timings")
                n = len(result["motions"])
                states = [x for x in a.states.split(",") if x]
                result["frames"], result["states"], result["angles"], result["contacts"], result["colours"] = {}, {}, {}, {}, {}
                for f in frames:
                    ev("vtmotionView.setFrame(%d)" % f)
                    result["frames"][str(f)] = [ev("vtmotionView.positions(%d)" % i) for i in range(n)]
                    result["contacts"][str(f)] = [ev("vtmotionView.contactsAt(%d)" % i) for i in range(n)]
                    result.setdefault("frame_of", {})[str(f)] = [ev("vtmotionView.frameOf(%d)" % i) for i in range(n)]
                    if states:
                        result["states"][str(f)] = [{j: ev("vtmotionView.state(%d, %s)" % (i, json.dumps(j))) for j in states}
                                                    for i in range(n)]
                        result["angles"][str(f)] = [{j: ev("vtmotionView.angles(%d, %s)" % (i, json.dumps(j))) for j in states}
                                                    for i in range(n)]
                        result["colours"][str(f)] = [{j: ev("vtmotionView.boneColour(%d, %s)" % (i, json.dumps(j))) for j in states}
                                                     for i in range(n)]
                if a.eval:
                    result["eval"] = ev(a.eval)
                if a.play_seconds > 0:
                    ev("vtmotionView.setFrame(0); vtmotionView.play(); 0")
                    b.pump(a.play_seconds)
                    result["stats"] = ev("vtmotionView.stats()")
                if a.frame is not None:
                    ev("vtmotionView.setFrame(%d)" % a.frame)
                if a.hover:
                    mi, joint = a.hover.split(":", 1)
                    at = ev("vtmotionView.screenOf(%d, %s)" % (int(mi), json.dumps(joint)))
                    for kind in ("mouseMoved",):
                        b.send("Input.dispatchMouseEvent", {"type": kind, "x": at["x"], "y": at["y"]}, session=s)
                    b.pump(0.3)
                    result["hover"] = {"at": at, "tip": ev("vtmotionView.tip()"), "panel": ev("vtmotionView.panel()")}
                if a.select:
                    mi, joint = a.select.split(":", 1)
                    result["panel"] = ev("vtmotionView.select(%d, %s)" % (int(mi), json.dumps(joint)))
                if a.screenshot:
                    b.pump(0.3)
                    shot = b.send("Page.captureScreenshot", {"format": "png"}, session=s)
                    with open(a.screenshot, "wb") as f:
                        f.write(base64.b64decode(shot["data"]))
            b.pump(0.2)
        except Exception as e:  # reported in OUT.json
            result["error"] = (result.get("error") or "") + "probe: %s: %s" % (type(e).__name__, e)
        finally:
            result["console_errors"] = console_errors(b.events)
            b.close()
    with open(a.out, "w") as f:
        json.dump(result, f)
    ok = result["ready"] and not result["error"] and not result["console_errors"]
    if not ok:
        print("view_page_probe: error=%s console_errors=%s" % (result["error"], result["console_errors"][:5]), file=sys.stderr)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
