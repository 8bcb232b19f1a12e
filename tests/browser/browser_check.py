#!/usr/bin/env python3
"""Open HTML pages in headless Chromium and fail on anything a reader would see broken.

A page passes when, after its load event,
  * every <img> has loaded (complete, naturalWidth > 0; lazy images are forced to load),
  * every local reference (href, src, srcset, <object data>, poster, action, CSS url())
    resolves to an existing file inside the page's directory, and every same-page
    anchor (#id) names an element of the page,
  * no reference and no request leaves the machine (only file: and data: URLs; the
    reports are offline documents),
  * there was no console error, no uncaught exception, no error log entry and no failed
    request.

Chromium is driven over the DevTools protocol on a pipe (--remote-debugging-pipe:
fd 3 carries commands to the browser, fd 4 its responses, NUL-separated JSON), with the
Python standard library only.

Subcommands
  pages FILE...                  check the given pages
  reports --auvdx BIN --data DIR run the tool's report-writing commands in a temporary
                                 directory and check every HTML file they write
  self-test                      pages with one known defect each must be rejected for
                                 that defect, and a clean page must be accepted

Exit status: 0 when everything passed, 1 otherwise (also when Chromium is missing).
"""

import argparse
import ctypes
import fcntl
import json
import os
import re
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.parse
import zlib

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-default-apps",
    "--disable-dev-shm-usage",
    "--mute-audio",
    "--remote-debugging-pipe",
)

# Evaluated in the page after its load event; returns what the page holds, the Python
# side judges it.
PAGE_SCRIPT = r"""
(async () => {
  const settle = (img) => new Promise((resolve) => {
    if (img.complete) { resolve(); return; }
    img.loading = 'eager';
    img.addEventListener('load', resolve, {once: true});
    img.addEventListener('error', resolve, {once: true});
    setTimeout(resolve, %(image_wait_ms)d);
  });
  const imgs = Array.from(document.images);
  await Promise.all(imgs.map(settle));
  const images = imgs.map((img) => ({
    src: img.getAttribute('src') || '',
    url: img.currentSrc || img.src || '',
    complete: img.complete,
    width: img.naturalWidth,
    height: img.naturalHeight,
  }));
  const refs = [];
  const add = (where, value, base) => {
    value = (value || '').trim();
    if (value === '') return;
    let url;
    try { url = new URL(value, base || document.baseURI).href; } catch (e) { url = ''; }
    refs.push({where: where, value: value, url: url});
  };
  const attrs = ['href', 'src', 'poster', 'action', 'formaction', 'xlink:href'];
  for (const el of document.querySelectorAll('*')) {
    const tag = el.tagName.toLowerCase();
    for (const a of Array.from(el.attributes)) {
      const name = a.name.toLowerCase();
      if (attrs.includes(name) || (name === 'data' && tag === 'object')) {
        add('<' + tag + ' ' + name + '>', a.value);
      } else if (name === 'srcset') {
        for (const part of a.value.split(',')) add('<' + tag + ' srcset>', part.trim().split(/\s+/)[0]);
      } else if (name === 'style') {
        for (const m of a.value.matchAll(/url\(\s*(['"]?)(.*?)\1\s*\)/g)) add('<' + tag + ' style> url()', m[2]);
      }
    }
  }
  for (const sheet of Array.from(document.styleSheets)) {
    let rules = [];
    try { rules = Array.from(sheet.cssRules); } catch (e) { continue; }
    for (const rule of rules) {
      for (const m of rule.cssText.matchAll(/url\(\s*(['"]?)(.*?)\1\s*\)/g)) {
        add('stylesheet url()', m[2], sheet.href || document.baseURI);
      }
    }
  }
  const anchors = [];
  for (const el of document.querySelectorAll('[id], a[name]')) {
    if (el.id) anchors.push(el.id);
    if (el.getAttribute('name')) anchors.push(el.getAttribute('name'));
  }
  return {
    url: document.URL,
    title: document.title,
    text_length: document.body ? document.body.innerText.length : 0,
    images: images,
    refs: refs,
    anchors: anchors,
  };
})()
"""


class CheckError(Exception):
    """The browser could not be driven (startup failure, protocol error, timeout)."""


def find_chromium():
    override = os.environ.get("AUVDX_CHROMIUM")
    if override:
        return override if os.access(override, os.X_OK) else None
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def chromium_missing_message():
    return ("FAIL: headless Chromium is required for the browser checks of the HTML reports, "
            "and none was found (looked for %s on PATH and $AUVDX_CHROMIUM). "
            "Run .ci/setup (it installs the Debian package 'chromium', as CI does), "
            "or set AUVDX_CHROMIUM to a Chromium executable." % ", ".join(CHROMIUM_NAMES))


class Browser:
    """One headless Chromium with a fresh profile, driven over --remote-debugging-pipe."""

    def __init__(self, executable, startup_timeout):
        self.tmp = tempfile.mkdtemp(prefix="auvdx-chromium-")
        self.stderr_path = os.path.join(self.tmp, "chromium.stderr")
        self.next_id = 0
        self.buffer = b""
        self.events = []
        self.proc = None
        self.cmd_w = None
        self.resp_r = None
        cmd_r, cmd_w = os.pipe()
        resp_r, resp_w = os.pipe()

        def child_fds():
            # The browser dies with this process, whatever ends it (PR_SET_PDEATHSIG).
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)
            # Move the pipe ends onto fds 3 and 4 without clobbering either on the way.
            a = fcntl.fcntl(cmd_r, fcntl.F_DUPFD, 10)
            b = fcntl.fcntl(resp_w, fcntl.F_DUPFD, 10)
            os.dup2(a, 3)
            os.dup2(b, 4)

        argv = [executable, *CHROMIUM_FLAGS,
                "--user-data-dir=" + os.path.join(self.tmp, "profile"), "about:blank"]
        try:
            with open(self.stderr_path, "wb") as err:
                self.proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL,
                                             stdout=subprocess.DEVNULL, stderr=err,
                                             preexec_fn=child_fds, pass_fds=(3, 4),
                                             start_new_session=True)
        except OSError as e:
            os.close(cmd_r)
            os.close(cmd_w)
            os.close(resp_r)
            os.close(resp_w)
            shutil.rmtree(self.tmp, ignore_errors=True)
            raise CheckError("cannot start %s: %s" % (executable, e)) from e
        os.close(cmd_r)
        os.close(resp_w)
        self.cmd_w = cmd_w
        self.resp_r = resp_r
        try:
            version = self.call("Browser.getVersion", {}, deadline=time.monotonic() + startup_timeout)
        except CheckError:
            self.close()
            raise
        self.version = version.get("product", "?")

    def stderr_tail(self, lines=15):
        # Without a session bus Chromium logs D-Bus failures; they say nothing about the page.
        try:
            with open(self.stderr_path, "r", errors="replace") as f:
                return "".join([line for line in f if "dbus" not in line][-lines:])
        except OSError:
            return ""

    def send(self, method, params, session=None):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = session
        data = json.dumps(message).encode() + b"\0"
        try:
            while data:
                written = os.write(self.cmd_w, data)
                data = data[written:]
        except OSError as e:
            raise CheckError("Chromium stopped accepting commands (%s)" % e) from e
        return self.next_id

    def read_message(self, deadline):
        while b"\0" not in self.buffer:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise CheckError("timed out waiting for Chromium")
            ready, _, _ = select.select([self.resp_r], [], [], remaining)
            if not ready:
                raise CheckError("timed out waiting for Chromium")
            chunk = os.read(self.resp_r, 1 << 20)
            if not chunk:
                raise CheckError("Chromium closed the DevTools pipe (exit status %s)"
                                 % self.proc.poll())
            self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(raw)

    def call(self, method, params, session=None, deadline=None):
        deadline = deadline if deadline is not None else time.monotonic() + 30
        wanted = self.send(method, params, session)
        while True:
            message = self.read_message(deadline)
            if message.get("id") == wanted:
                if "error" in message:
                    raise CheckError("%s failed: %s" % (method, message["error"].get("message")))
                return message.get("result", {})
            if "method" in message:
                self.events.append(message)

    def wait_event(self, method, session, deadline, start=0):
        """Returns the first event `method` of `session` at index >= start."""
        index = start
        while True:
            while index < len(self.events):
                event = self.events[index]
                index += 1
                if event.get("sessionId") == session and event.get("method") == method:
                    return event
                if event.get("sessionId") == session and event.get("method") == "Page.javascriptDialogOpening":
                    self.send("Page.handleJavaScriptDialog", {"accept": True}, session)
            message = self.read_message(deadline)
            if "method" in message:
                self.events.append(message)

    def drain(self, seconds):
        deadline = time.monotonic() + seconds
        try:
            while True:
                message = self.read_message(deadline)
                if "method" in message:
                    self.events.append(message)
        except CheckError:
            if self.proc.poll() is not None:
                raise

    def close(self):
        if self.proc is not None and self.proc.poll() is None:
            try:
                self.send("Browser.close", {})
                self.proc.wait(timeout=10)
            except (CheckError, subprocess.TimeoutExpired):
                pass
        if self.proc is not None and self.proc.poll() is None:
            # A hung browser: end it and the helpers it started (its own process group).
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.proc.wait(timeout=10)
        if self.proc is not None:
            # Helpers (zygote, GPU process) may outlive the browser for a moment.
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for fd in (self.cmd_w, self.resp_r):
            if fd is not None:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self.cmd_w = self.resp_r = None
        shutil.rmtree(self.tmp, ignore_errors=True)


def remote_text(obj):
    """Readable text of a Runtime.RemoteObject."""
    if "value" in obj:
        return str(obj["value"])
    return obj.get("description") or obj.get("unserializableValue") or obj.get("type", "?")


class PageResult:
    def __init__(self, path):
        self.path = path
        self.images = []
        self.images_ok = 0
        self.refs_checked = 0
        self.local_files = 0
        self.anchors_checked = 0
        self.problems = []  # (kind, detail)

    def add(self, kind, detail):
        self.problems.append((kind, detail))

    def kinds(self):
        return {kind for kind, _ in self.problems}

    def summary(self, label, status=None):
        status = status or ("OK  " if not self.problems else "FAIL")
        return ("%s %s: %d/%d images loaded, %d links checked (%d local files, %d anchors), %d errors"
                % (status, label, self.images_ok, len(self.images), self.refs_checked,
                   self.local_files, self.anchors_checked, len(self.problems)))


def inside(path, root):
    path = os.path.realpath(path)
    root = os.path.realpath(root)
    return path == root or path.startswith(root + os.sep)


def check_reference(result, ref, page_path, root, anchors):
    where, value, url = ref["where"], ref["value"], ref["url"]
    result.refs_checked += 1
    if not url:
        result.add("broken-link", "%s %r is not a valid URL" % (where, value))
        return
    parts = urllib.parse.urlsplit(url)
    scheme = parts.scheme.lower()
    if scheme == "data":
        return
    if scheme != "file" or parts.netloc not in ("", "localhost"):
        result.add("external-link", "%s %r leaves the machine (%s); reports are offline" % (where, value, url))
        return
    target = urllib.parse.unquote(parts.path)
    if os.path.realpath(target) == os.path.realpath(page_path) and parts.fragment:
        result.anchors_checked += 1
        fragment = urllib.parse.unquote(parts.fragment)
        if fragment not in anchors:
            result.add("broken-link", "%s %r: the page has no element with id or name %r" % (where, value, fragment))
        return
    result.local_files += 1
    if not os.path.exists(target):
        result.add("broken-link", "%s %r: %s does not exist" % (where, value, target))
    elif not inside(target, root):
        result.add("broken-link", "%s %r: %s lies outside the report's directory %s (a report must be self-contained)"
                   % (where, value, target, root))


def check_page(browser, page_path, root=None, page_timeout=120.0, settle_seconds=0.5):
    page_path = os.path.abspath(page_path)
    root = os.path.abspath(root) if root else os.path.dirname(page_path)
    result = PageResult(page_path)
    if not os.path.isfile(page_path):
        result.add("missing-page", "%s does not exist" % page_path)
        return result
    deadline = time.monotonic() + page_timeout
    url = "file://" + urllib.parse.quote(page_path)
    target = browser.call("Target.createTarget", {"url": "about:blank"}, deadline=deadline)["targetId"]
    session = browser.call("Target.attachToTarget", {"targetId": target, "flatten": True},
                           deadline=deadline)["sessionId"]
    try:
        for domain in ("Runtime", "Log", "Page", "Network"):
            browser.call(domain + ".enable", {}, session, deadline)
        start = len(browser.events)
        navigation = browser.call("Page.navigate", {"url": url}, session, deadline)
        if navigation.get("errorText"):
            result.add("navigation", "%s: %s" % (url, navigation["errorText"]))
            return result
        browser.wait_event("Page.loadEventFired", session, deadline, start)
        script = PAGE_SCRIPT % {"image_wait_ms": 15000}
        evaluated = browser.call("Runtime.evaluate",
                                 {"expression": script, "awaitPromise": True, "returnByValue": True},
                                 session, deadline)
        browser.drain(settle_seconds)
        if "exceptionDetails" in evaluated:
            raise CheckError("the page script failed: %s" % evaluated["exceptionDetails"].get("text"))
        page = evaluated["result"]["value"]
        events = [e for e in browser.events[start:] if e.get("sessionId") == session]
    finally:
        try:
            browser.call("Target.closeTarget", {"targetId": target}, deadline=time.monotonic() + 10)
        except CheckError:
            pass

    requests = {}
    for event in events:
        method, params = event["method"], event.get("params", {})
        if method == "Network.requestWillBeSent":
            request_url = params["request"]["url"]
            requests[params["requestId"]] = request_url
            scheme = urllib.parse.urlsplit(request_url).scheme.lower()
            if scheme not in ("file", "data"):
                result.add("external-request", "the page requested %s" % request_url)
        elif method == "Network.loadingFailed":
            result.add("request-failed", "%s: %s%s" % (
                requests.get(params.get("requestId"), "request " + str(params.get("requestId"))),
                params.get("errorText", "failed"), " (canceled)" if params.get("canceled") else ""))
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            text = " ".join(remote_text(a) for a in params.get("args", []))
            result.add("console-error", "console.%s: %s" % (params["type"], text))
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            text = remote_text(details["exception"]) if "exception" in details else details.get("text", "?")
            result.add("exception", "uncaught exception: %s" % text)
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            entry = params["entry"]
            result.add("log-error", "%s: %s %s" % (entry.get("source", "log"), entry.get("text", ""),
                                                    entry.get("url", "")))
        elif method == "Page.javascriptDialogOpening":
            result.add("dialog", "the page opened a %s dialog: %s" % (params.get("type"), params.get("message")))
        elif method in ("Inspector.targetCrashed", "Target.targetCrashed"):
            result.add("crash", "the page crashed")

    result.images = page["images"]
    for image in page["images"]:
        if image["complete"] and image["width"] > 0:
            result.images_ok += 1
        else:
            result.add("image-not-loaded", "<img src=%r> did not load (%s, naturalWidth %d)" % (
                image["src"], "complete" if image["complete"] else "still loading", image["width"]))
    anchors = set(page["anchors"])
    for ref in page["refs"]:
        check_reference(result, ref, page_path, root, anchors)
    return result


def print_result(result, label, status=None):
    print(result.summary(label, status), flush=True)
    for kind, detail in result.problems:
        print("       [%s] %s" % (kind, detail), flush=True)


def limit(args, seconds):
    """`seconds`, cut to what is left of --total-timeout (so the test ends before ctest kills it)."""
    return max(0.1, min(seconds, args.end - time.monotonic()))


def open_browser(args):
    executable = find_chromium()
    if executable is None:
        print(chromium_missing_message(), flush=True)
        return None
    try:
        browser = Browser(executable, limit(args, args.startup_timeout))
    except CheckError as e:
        print("FAIL: %s" % e, flush=True)
        return None
    print("browser: %s (%s)" % (browser.version, executable), flush=True)
    return browser


def check_pages(browser, pages, args, labels=None):
    """Checks each page; returns the results (None for a page the browser could not check)."""
    results = []
    for i, page in enumerate(pages):
        label = labels[i] if labels else page
        try:
            result = check_page(browser, page, page_timeout=limit(args, args.page_timeout))
        except CheckError as e:
            print("FAIL %s: the browser could not check it: %s" % (label, e), flush=True)
            tail = browser.stderr_tail()
            if tail:
                print("       chromium stderr (last lines):\n" + tail, flush=True)
            results.append(None)
            if browser.proc.poll() is not None:
                break
            continue
        print_result(result, label)
        results.append(result)
    return results


def cmd_pages(args):
    browser = open_browser(args)
    if browser is None:
        return 1
    try:
        results = check_pages(browser, args.files, args)
    finally:
        browser.close()
    ok = len(results) == len(args.files) and all(r is not None and not r.problems for r in results)
    return 0 if ok else 1


# The tool's HTML-writing commands: (directory, label, [argument lists run in order],
# [pages the directory must hold]); every HTML file found under the directory is checked.
def report_commands(data):
    def path(*parts):
        return os.path.join(data, *parts)

    scenario = path("scenarios", "qv-linear.yaml")
    space = path("spaces", "gains-qv.yaml")
    gains = path("gains", "eq26-qv-linear.yaml")
    sweep = ["sweep", "--scenario", scenario, "--xg=-0.2:0.2:3", "--zg=0:0.2:3",
             "--param", "duration_s=30"]
    return [
        ("D1", "reproduce", [["reproduce", "--out", "D1"]], ["report.html"]),
        ("D2", "tune", [["tune", "--scenario", scenario, "--space", space, "--method", "heuristic",
                         "--budget", "20", "--duration", "30", "--out", "D2"]], ["report.html"]),
        ("D3", "sweep + report", [sweep + ["--out", "D3"], ["report", "D3"]], ["report.html"]),
        ("D4", "montecarlo", [["montecarlo", "--scenario", scenario, "--controllers", "qv",
                               "--gains", "qv=" + gains,
                               "--uncertainty", path("uncertainty", "coefficients-20pct.yaml"),
                               "--samples", "16", "--out", "D4"]], ["report.html"]),
        # A robust space: tune also writes the Monte Carlo study of the tuned gains.
        ("D5", "robust tune", [["tune", "--scenario", scenario,
                                "--space", path("spaces", "gains-qv-robust-cvar.yaml"),
                                "--method", "heuristic", "--budget", "2", "--duration", "30",
                                "--mc-samples", "8", "--out", "D5"]],
         ["report.html", os.path.join("montecarlo", "report.html")]),
        ("D6", "sensitivity local", [["sensitivity", "--method", "local", "--scenario", scenario,
                                      "--duration", "30", "--out", "D6"]], ["report.html"]),
        ("D7", "sensitivity morris", [["sensitivity", "--method", "morris", "--scenario", scenario,
                                       "--controllers", "qv", "--duration", "30",
                                       "--uncertainty", path("uncertainty", "gains-x2.yaml"),
                                       "--trajectories", "4", "--out", "D7"]], ["report.html"]),
        ("D8", "sensitivity sobol", [["sensitivity", "--method", "sobol", "--scenario", scenario,
                                      "--controllers", "qv", "--duration", "30",
                                      "--uncertainty", path("uncertainty", "groups-6.yaml"),
                                      "--samples", "16", "--out", "D8"]], ["report.html"]),
        ("D9", "sweep + derivative maps + report",
         [sweep + ["--out", "D9"],
          ["sensitivity", "--method", "local", "--scenario", scenario, "--duration", "30",
           "--grid", "x_g=-0.2:0.2:3", "--grid", "z_g=0:0.2:3", "--out", os.path.join("D9", "dmaps")],
          ["report", "D9", "--derivatives", os.path.join("D9", "dmaps")]],
         ["report.html", os.path.join("dmaps", "report.html")]),
    ]


def cmd_reports(args):
    auvdx = os.path.abspath(args.auvdx)
    data = os.path.abspath(args.data)
    executable = find_chromium()
    if executable is None:
        print(chromium_missing_message(), flush=True)
        return 1
    work = tempfile.mkdtemp(prefix="auvdx-browser-reports-")
    failed = False
    try:
        pages, labels = [], []
        for directory, label, commands, required in report_commands(data):
            for argv in commands:
                print("$ auvdx %s" % " ".join(argv), flush=True)
                try:
                    run = subprocess.run([auvdx, *argv], cwd=work, stdin=subprocess.DEVNULL,
                                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                         timeout=limit(args, args.command_timeout))
                except subprocess.TimeoutExpired:
                    print("FAIL %s: auvdx %s did not finish in time (--command-timeout %g s, --total-timeout %g s)"
                          % (label, argv[0], args.command_timeout, args.total_timeout), flush=True)
                    failed = True
                    break
                if run.returncode != 0:
                    print("FAIL %s: auvdx %s exited with %d:\n%s" % (
                        label, argv[0], run.returncode, run.stdout.decode(errors="replace")[-3000:]))
                    failed = True
                    break
            out = os.path.join(work, directory)
            for name in required:
                if not os.path.isfile(os.path.join(out, name)):
                    print("FAIL %s: %s was not written" % (label, os.path.join(directory, name)),
                          flush=True)
                    failed = True
            found = sorted(os.path.join(dirpath, name)
                           for dirpath, _, names in os.walk(out) for name in names
                           if name.lower().endswith((".html", ".htm")))
            for page in found:
                pages.append(page)
                labels.append("%s (%s)" % (os.path.relpath(page, work), label))
        if not pages:
            return 1
        browser = open_browser(args)
        if browser is None:
            return 1
        try:
            results = check_pages(browser, pages, args, labels)
        finally:
            browser.close()
        if len(results) != len(pages) or any(r is None or r.problems for r in results):
            failed = True
    finally:
        if args.keep:
            print("kept %s" % work)
        else:
            shutil.rmtree(work, ignore_errors=True)
    print("browser check of the reports: %s" % ("FAILED" if failed else "passed"), flush=True)
    return 1 if failed else 0


def tiny_png():
    """A valid 2x2 RGB PNG, written with the standard library."""
    def chunk(kind, body):
        return (len(body).to_bytes(4, "big") + kind + body
                + (zlib.crc32(kind + body) & 0xFFFFFFFF).to_bytes(4, "big"))
    header = (2).to_bytes(4, "big") + (2).to_bytes(4, "big") + bytes([8, 2, 0, 0, 0])
    rows = b"".join(b"\0" + bytes([200, 30, 30]) * 2 for _ in range(2))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows))
            + chunk(b"IEND", b""))


def page(body, head=""):
    return ("<!doctype html><html><head><meta charset='utf-8'><title>checker self-test</title>%s</head>"
            "<body>%s</body></html>" % (head, body))


# (file name, page text, the problem kinds the checker must report, all of them).
SELF_TEST_PAGES = [
    ("missing-image.html", page("<img src='figures/none.png' alt='x'>"),
     {"image-not-loaded"}),
    ("not-an-image.html", page("<img src='notes.txt' alt='x'>"),
     {"image-not-loaded"}),
    ("lazy-missing-image.html",
     page("<div style='height:20000px'></div><img loading='lazy' src='figures/none.svg' alt='x'>"),
     {"image-not-loaded"}),
    ("broken-link.html", page("<p><a href='sweep.csv'>the table</a></p>"),
     {"broken-link"}),
    ("broken-anchor.html", page("<p><a href='#results'>results</a></p><h2 id='other'>x</h2>"),
     {"broken-link"}),
    ("link-outside.html", page("<p><a href='../outside.txt'>elsewhere</a></p>"),
     {"broken-link"}),
    ("external-link.html", page("<p><a href='https://example.org/paper.pdf'>paper</a></p>"),
     {"external-link"}),
    ("missing-stylesheet.html", page("<p>x</p>", "<link rel='stylesheet' href='style.css'>"),
     {"broken-link", "request-failed"}),
    ("external-image.html", page("<img src='http://127.0.0.1:9/figure.png' alt='x'>"),
     {"external-link", "external-request", "image-not-loaded"}),
    ("console-error.html", page("<p>x</p><script>console.error('figure data missing')</script>"),
     {"console-error"}),
    ("exception.html", page("<p>x</p><script>undefinedFunction()</script>"),
     {"exception"}),
    ("late-exception.html",
     page("<p>x</p><script>setTimeout(() => { throw new Error('late') }, 50)</script>"),
     {"exception"}),
    ("bad-report.html",
     page("<h1>report</h1><img src='figures/heatmap.png' alt='x'><a href='summary.json'>summary</a>"
          "<script>console.error('no data')</script>"),
     {"image-not-loaded", "broken-link", "console-error"}),
]

GOOD_PAGE = page(
    "<h1 id='top'>report</h1><p><img src='figures/ok.png' alt='ok'> "
    "<img src='figures/ok.svg' alt='ok'></p>"
    "<p><a href='notes.txt'>notes</a> <a href='figures/ok.svg'>svg</a> <a href='#top'>top</a> "
    "<a href='data:text/plain,hello'>inline</a></p>"
    "<script>console.log('fine'); console.warn('a warning is not an error')</script>",
    "<style>body{font-family:sans-serif}</style>")

GOOD_SVG = ("<svg xmlns='http://www.w3.org/2000/svg' width='40' height='20' viewBox='0 0 40 20'>"
            "<rect width='40' height='20' fill='#36c'/></svg>")


def cmd_self_test(args):
    browser = open_browser(args)
    if browser is None:
        return 1
    work = tempfile.mkdtemp(prefix="auvdx-browser-selftest-")
    failures = []
    try:
        site = os.path.join(work, "site")
        os.makedirs(os.path.join(site, "figures"))
        with open(os.path.join(work, "outside.txt"), "w") as f:
            f.write("outside the report directory\n")
        with open(os.path.join(site, "notes.txt"), "w") as f:
            f.write("plain text, not an image\n")
        with open(os.path.join(site, "figures", "ok.png"), "wb") as f:
            f.write(tiny_png())
        with open(os.path.join(site, "figures", "ok.svg"), "w") as f:
            f.write(GOOD_SVG)
        with open(os.path.join(site, "good.html"), "w") as f:
            f.write(GOOD_PAGE)
        for name, text, _ in SELF_TEST_PAGES:
            with open(os.path.join(site, name), "w") as f:
                f.write(text)
        try:
            good = check_page(browser, os.path.join(site, "good.html"), page_timeout=limit(args, args.page_timeout))
            print_result(good, "good.html (must pass)")
            if good.problems or good.images_ok != 2 or good.local_files != 4 or good.anchors_checked != 1:
                failures.append("the clean page was not accepted with 2 images, 4 local files and 1 anchor")
            for name, _, expected in SELF_TEST_PAGES:
                result = check_page(browser, os.path.join(site, name), page_timeout=limit(args, args.page_timeout))
                missed = expected - result.kinds()
                print_result(result, "%s (must be rejected for %s)" % (name, ", ".join(sorted(expected))),
                             "REJECTED (as required)" if not missed else "NOT REJECTED for " + ", ".join(sorted(missed)))
                if missed:
                    failures.append("%s was not rejected for %s" % (name, ", ".join(sorted(missed))))
        except CheckError as e:
            failures.append("the browser could not check the self-test pages: %s\n%s" % (e, browser.stderr_tail()))
    finally:
        browser.close()
        shutil.rmtree(work, ignore_errors=True)
    for failure in failures:
        print("FAIL: " + failure, flush=True)
    print("checker self-test: %s" % ("FAILED" if failures else "passed"), flush=True)
    return 1 if failures else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--startup-timeout", type=float, default=60.0, help="seconds for Chromium to start")
    parser.add_argument("--page-timeout", type=float, default=120.0, help="seconds per page")
    parser.add_argument("--total-timeout", type=float, default=540.0,
                        help="seconds for everything (keep below the ctest TIMEOUT)")
    sub = parser.add_subparsers(dest="command", required=True)
    pages = sub.add_parser("pages", help="check the given HTML files")
    pages.add_argument("files", nargs="+")
    reports = sub.add_parser("reports", help="write the tool's reports and check them")
    reports.add_argument("--auvdx", required=True, help="the auvdx executable")
    reports.add_argument("--data", required=True, help="the bundled data directory")
    reports.add_argument("--command-timeout", type=float, default=300.0, help="seconds per auvdx command")
    reports.add_argument("--keep", action="store_true", help="keep the temporary directory")
    sub.add_parser("self-test", help="the checker must reject known-bad pages and accept a clean one")
    args = parser.parse_args()
    args.end = time.monotonic() + args.total_timeout
    # A terminated check still closes its browser and removes its temporary directories.
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))
    handlers = {"pages": cmd_pages, "reports": cmd_reports, "self-test": cmd_self_test}
    return handlers[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
