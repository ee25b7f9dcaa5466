"""A small driver of headless Chromium through the DevTools protocol, for the web tests.

Python 3 standard library only. Chromium talks DevTools over two pipes (--remote-debugging-pipe:
it reads commands on fd 3 and writes replies and events on fd 4, each a JSON text ended by a NUL
byte), so no websocket or port is needed. Every wait has a deadline, a watchdog kills the browser
when its whole life passes `lifetime` seconds, and close() (also on exceptions, through `with`)
kills its process group and, by pid, whatever else names its temporary profile (the crash
handler), then removes the profile: no Chromium outlives a test.

    with Browser(width=400, height=300) as b:
        b.open("http://127.0.0.1:8000/page.html")
        b.wait_for("window.ready === true", timeout=10)
        b.canvas_png("frame.png")            # the canvas's own pixels, lossless
        print(b.console, b.metrics("first-frame"))

See tests/viewer/web/README.md.
"""
import base64
import contextlib
import fcntl
import functools
import http.server
import json
import os
import shutil
import signal
import tempfile
import threading
import time

INSTALL_HINT = "chromium is not installed: scripts/deps.sh installs it (Debian package chromium)"

# WebGL 2 without a GPU or a display (checked with Debian 12's chromium 156): ANGLE on SwiftShader.
FLAGS = ["--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--remote-debugging-pipe", "--no-first-run", "--no-default-browser-check",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-default-apps", "--disable-extensions", "--mute-audio", "--hide-scrollbars",
         "--disable-dev-shm-usage", "--password-store=basic", "--use-mock-keychain"]


class CdpError(Exception):
    """A DevTools command failed, the browser died, or a deadline passed."""


class JsError(CdpError):
    """The page's JavaScript threw (or a promise rejected): the message is the JS exception text."""


class CdpTimeout(CdpError):
    """A deadline passed (the message says what was awaited and for how long)."""


def find_chromium():
    """Chromium's path, or raises CdpError with the install hint."""
    path = shutil.which("chromium")
    if not path:
        raise CdpError(INSTALL_HINT)
    return path


class Browser:
    """One headless Chromium with one page (a tab), `width` x `height` CSS pixels at scale 1.

    `timeout` is the default deadline of each call in seconds; `lifetime` bounds the whole
    browser (the watchdog kills it then, and every pending call fails). Use it as a context
    manager, or call close() yourself in a finally.
    `console`: every console message, uncaught exception and browser log entry of the page, in
    order, as dicts {"level": "log"|"info"|"warning"|"error"|"debug", "source":
    "console"|"exception"|"log", "text": str}.
    """

    def __init__(self, width=400, height=300, timeout=20.0, lifetime=120.0, chromium=None,
                 extra_flags=()):
        self.width, self.height, self.timeout = width, height, timeout
        self.console = []
        self._chromium = chromium or find_chromium()
        self._extra = list(extra_flags)
        self._lifetime = lifetime
        self._proc = None
        self._profile = None
        self._profile_path = None
        self._next_id = 0
        self._replies = {}
        self._abandoned = set()  # ids whose send() timed out
        self._events = []  # (method, params) of the page session, for wait_event
        self._cond = threading.Condition()
        self._dead = None  # why the connection ended, once it has
        self._session = None
        self._workers = set()  # sessions of the page's workers (auto-attached, for the throttle)
        self._rules = []  # the throttle's rules, given to each worker as it starts
        self._write_lock = threading.Lock()
        self._watchdog = None
        self._log = None

    # Life.

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def start(self):
        self._profile = tempfile.mkdtemp(prefix="hanim-cdp-")
        self._profile_path = self._profile  # kept after close() removes the directory
        # Above 9, so that none of them is 0 to 4 already when the child's fds are set.
        to_chrome_r, to_chrome_w, from_chrome_r, from_chrome_w = _high(*os.pipe(), *os.pipe())
        self._log = open(os.path.join(self._profile, "chromium.log"), "w+b")
        args = [self._chromium, *FLAGS, "--user-data-dir=" + os.path.join(self._profile, "user"),
                "--window-size=%d,%d" % (self.width, self.height), *self._extra, "about:blank"]
        # posix_spawn puts the pipes on fds 3 and 4 (every other fd of ours is close-on-exec) and
        # setsid makes Chromium and all its helpers one process group, killed as one.
        null = os.open(os.devnull, os.O_RDONLY)
        # Chromium's crash handler (which leaves the process group) keeps its database under the
        # config dir: in the profile, it names the profile, and close() finds it by that.
        env = dict(os.environ, XDG_CONFIG_HOME=os.path.join(self._profile, "config"),
                   XDG_CACHE_HOME=os.path.join(self._profile, "cache"))
        try:
            self._proc = _Process(args, env, [(os.POSIX_SPAWN_DUP2, null, 0),
                                         (os.POSIX_SPAWN_DUP2, self._log.fileno(), 1),
                                         (os.POSIX_SPAWN_DUP2, self._log.fileno(), 2),
                                         (os.POSIX_SPAWN_DUP2, to_chrome_r, 3),
                                         (os.POSIX_SPAWN_DUP2, from_chrome_w, 4)])
        finally:
            for fd in (null, to_chrome_r, from_chrome_w):
                os.close(fd)
        self._out, self._in = to_chrome_w, from_chrome_r
        self._watchdog = threading.Timer(self._lifetime, self._expire)
        self._watchdog.daemon = True
        self._watchdog.start()
        threading.Thread(target=self._read_loop, daemon=True).start()
        try:
            self._attach()
        except BaseException:
            self.close()
            raise

    def _attach(self):
        target = self.send("Target.createTarget", {"url": "about:blank"}, session=False)
        self._session = self.send("Target.attachToTarget",
                                  {"targetId": target["targetId"], "flatten": True},
                                  session=False)["sessionId"]
        for domain in ("Page", "Runtime", "Network", "Log"):
            self.send(domain + ".enable")
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": self.width, "height": self.height, "deviceScaleFactor": 1,
                   "mobile": False})
        # A worker's fetches escape the page's throttle (measured): each worker is attached and
        # held at its start until _dispatch has given it the throttle too.
        self.send("Target.setAutoAttach",
                  {"autoAttach": True, "waitForDebuggerOnStart": True, "flatten": True})

    def _expire(self):
        # Under the lock, so that calls fail with this reason (not the pipe's end) and only once
        # every process is gone.
        with self._cond:
            self._kill()
            self._kill_strays()
            self._fail("the browser's lifetime of %.0f s passed; killed" % self._lifetime)

    def _kill(self):
        if self._proc and self._proc.poll() is None:
            try:
                os.killpg(self._proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if self._proc:
            try:
                self._proc.wait(timeout=10)
            except TimeoutError:
                pass

    def close(self):
        """Kills the browser and its helpers and removes the profile. Safe to call twice."""
        if self._watchdog:
            self._watchdog.cancel()
        if self._proc and self._proc.poll() is None:
            # Browser.close lets it exit cleanly; the kill below is the guarantee.
            try:
                self.send("Browser.close", session=False, timeout=2)
            except CdpError:
                pass
            try:
                self._proc.wait(timeout=3)
            except TimeoutError:
                pass
        self._kill()
        self._kill_strays()
        self._fail("closed")
        for fd in ("_out", "_in"):
            if getattr(self, fd, None) is not None:
                try:
                    os.close(getattr(self, fd))
                except OSError:
                    pass
                setattr(self, fd, None)
        if self._log:
            self._log.close()
            self._log = None
        if self._profile:
            shutil.rmtree(self._profile, ignore_errors=True)
            self._profile = None

    def processes(self):
        """The live (not zombie) processes of this browser: its session (Chromium and all its
        helpers) and any process naming its profile (the crash handler). Empty after close()."""
        found = []
        if not self._proc or not self._profile_path:
            return found
        mark = self._profile_path.encode()
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                with open("/proc/%s/stat" % entry, "rb") as f:
                    stat = f.read().rsplit(b")", 1)[1].split()
                with open("/proc/%s/cmdline" % entry, "rb") as f:
                    cmdline = f.read()
            except OSError:
                continue
            state, session = stat[0], int(stat[3])  # after "(comm)": state ppid pgrp session
            if state != b"Z" and (session == self.pid or mark in cmdline):
                found.append(int(entry))
        return found

    def _kill_strays(self):
        """SIGKILL, by pid, every process processes() lists, until none is left (5 s at most)."""
        if not self._proc:
            return
        deadline = time.monotonic() + 5
        while True:
            strays = self.processes()
            if not strays or time.monotonic() >= deadline:
                return
            for pid in strays:
                try:
                    os.kill(pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
            time.sleep(0.05)

    @property
    def profile_path(self):
        """The temporary profile directory (removed by close(); its name stays in processes')."""
        return self._profile_path

    @property
    def pid(self):
        """Chromium's process id (its process group's id too)."""
        return self._proc.pid if self._proc else None

    def log_tail(self, n=2000):
        """The last n bytes of Chromium's own stderr (for messages when it dies)."""
        if not self._log:
            return ""
        self._log.flush()
        self._log.seek(0, os.SEEK_END)
        size = self._log.tell()
        self._log.seek(max(0, size - n))
        return self._log.read().decode("utf-8", "replace")

    # The protocol.

    def _fail(self, why):
        with self._cond:
            if self._dead is None:
                self._dead = why
            self._cond.notify_all()

    def _read_loop(self):
        buf = b""
        while True:
            try:
                chunk = os.read(self._in, 1 << 16)
            except (OSError, TypeError):
                chunk = b""
            if not chunk:
                self._fail("Chromium closed the DevTools pipe (it exited)")
                return
            buf += chunk
            while b"\0" in buf:
                text, buf = buf.split(b"\0", 1)
                self._dispatch(json.loads(text))

    def _dispatch(self, msg):
        if "id" in msg:
            with self._cond:
                # Posted commands have negative ids; nobody waits for those or abandoned ones.
                if msg["id"] > 0 and msg["id"] not in self._abandoned:
                    self._replies[msg["id"]] = msg
                self._abandoned.discard(msg["id"])
                self._cond.notify_all()
            return
        method, params = msg.get("method", ""), msg.get("params", {})
        session = msg.get("sessionId")
        if method == "Target.attachedToTarget" and session == self._session:
            # Its console and uncaught errors come through the page's Log already.
            child = params["sessionId"]
            if params.get("targetInfo", {}).get("type") == "worker":
                self._workers.add(child)
                self._post("Network.enable", {}, child)
                self._post("Network.emulateNetworkConditionsByRule",
                           {"offline": False, "matchedNetworkConditions": self._rules}, child)
            self._post("Runtime.runIfWaitingForDebugger", {}, child)
        elif method == "Target.detachedFromTarget":
            self._workers.discard(params.get("sessionId"))
        entry = _console_entry(method, params)
        with self._cond:
            if entry:
                self.console.append(entry)
            if session == self._session:
                self._events.append((method, params))
            self._cond.notify_all()

    def _write(self, msg):
        with self._write_lock:
            data = json.dumps(msg).encode() + b"\0"
            while data:
                data = data[os.write(self._out, data):]

    def _post(self, method, params, session):
        """Sends a command without waiting for its reply (for the reader thread, which cannot
        wait for replies it reads itself)."""
        with self._cond:
            self._next_id += 1
            mid = -self._next_id
        try:
            self._write({"id": mid, "method": method, "params": params, "sessionId": session})
        except (OSError, TypeError):
            pass

    def send(self, method, params=None, session=True, timeout=None):
        """Sends one DevTools command and returns its result: to the page (session=True), the
        browser (False) or the session id given. Raises CdpError with the protocol's message, or
        CdpTimeout."""
        timeout = self.timeout if timeout is None else timeout
        with self._cond:
            if self._dead:
                raise CdpError("%s: no browser (%s)" % (method, self._dead))
            self._next_id += 1
            mid = self._next_id
        msg = {"id": mid, "method": method, "params": params or {}}
        if isinstance(session, str):
            msg["sessionId"] = session
        elif session and self._session:
            msg["sessionId"] = self._session
        try:
            self._write(msg)
        except (OSError, TypeError) as e:
            raise CdpError("%s: cannot write to Chromium (%s)" % (method, e))
        deadline = time.monotonic() + timeout
        with self._cond:
            while mid not in self._replies:
                left = deadline - time.monotonic()
                if self._dead:
                    raise CdpError("%s: %s\n%s" % (method, self._dead, self.log_tail()))
                if left <= 0:
                    self._abandoned.add(mid)
                    raise CdpTimeout("%s: no reply within %.1f s" % (method, timeout))
                self._cond.wait(left)
            reply = self._replies.pop(mid)
        if "error" in reply:
            raise CdpError("%s: %s" % (method, reply["error"].get("message", reply["error"])))
        return reply.get("result", {})

    def wait_event(self, method, timeout=None, since=0):
        """The params of the first event `method` at index >= since of the page's events; raises
        CdpTimeout. (len(self.events()) before an action is the `since` that sees only its
        events.)"""
        timeout = self.timeout if timeout is None else timeout
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for m, p in self._events[since:]:
                    if m == method:
                        return p
                left = deadline - time.monotonic()
                if self._dead:
                    raise CdpError("waiting for %s: %s" % (method, self._dead))
                if left <= 0:
                    raise CdpTimeout("%s did not come within %.1f s" % (method, timeout))
                self._cond.wait(left)

    def events(self):
        """A copy of the page's events so far, as (method, params)."""
        with self._cond:
            return list(self._events)

    # The page.

    def open(self, url, timeout=None):
        """Navigates to url and waits for its load event; raises CdpError when the page cannot be
        fetched (the network's error text) and CdpTimeout when it does not load in time. An HTTP
        error status (404) still loads a page: check it with eval or the console."""
        since = len(self.events())
        result = self.send("Page.navigate", {"url": url}, timeout=timeout)
        if result.get("errorText"):
            raise CdpError("open %s: %s" % (url, result["errorText"]))
        self.wait_event("Page.loadEventFired", timeout=timeout, since=since)

    def eval(self, js, await_promise=True, timeout=None):
        """The value of the JavaScript expression js in the page (JSON-able values; a promise is
        awaited unless await_promise=False). Raises JsError with the exception's text when js
        throws or its promise rejects, CdpTimeout when it takes longer than timeout."""
        timeout = self.timeout if timeout is None else timeout
        r = self.send("Runtime.evaluate",
                      {"expression": js, "awaitPromise": await_promise, "returnByValue": True,
                       "userGesture": True, "timeout": int(timeout * 1000)},
                      timeout=timeout + 1)
        if "exceptionDetails" in r:
            d = r["exceptionDetails"]
            raise JsError(d.get("exception", {}).get("description") or d.get("text", "?"))
        return r.get("result", {}).get("value")

    def wait_for(self, js_condition, timeout=None, poll=0.05):
        """Polls the expression until it is truthy and returns its value; raises CdpTimeout with
        the condition, the time, its last value and the page's console errors."""
        timeout = self.timeout if timeout is None else timeout
        deadline = time.monotonic() + timeout
        last = None
        while True:
            left = deadline - time.monotonic()
            try:
                last = self.eval(js_condition, timeout=max(0.1, left))
            except JsError as e:
                last = "threw: %s" % e
            except CdpTimeout:
                # The renderer can stall for seconds (seen: 3-4 s, about 1 s after a load), which
                # is "not yet" here, not a failure.
                last = "no answer: the page was busy"
            else:
                if last:
                    return last
            if time.monotonic() >= deadline:
                errors = [c["text"] for c in self.console if c["level"] == "error"]
                raise CdpTimeout("wait_for(%s): not true after %.1f s (last value %r); console "
                                 "errors: %s" % (js_condition, timeout, last, errors or "none"))
            time.sleep(poll)

    def screenshot(self, path):
        """The viewport as Chromium composites it (PNG) written to path."""
        data = self.send("Page.captureScreenshot", {"format": "png"})["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))

    def canvas_png(self, path, expr="document.querySelector('canvas').toDataURL('image/png')"):
        """The canvas's own pixels as a PNG written to path: expr evaluates to a PNG data URL
        (by default the page's first canvas). A WebGL canvas keeps its pixels for toDataURL only
        with preserveDrawingBuffer: true, or when expr draws and reads in the same task."""
        url = self.eval(expr)
        prefix = "data:image/png;base64,"
        if not isinstance(url, str) or not url.startswith(prefix):
            raise CdpError("canvas_png: %s did not give a PNG data URL (%r)" % (expr, str(url)[:80]))
        with open(path, "wb") as f:
            f.write(base64.b64decode(url[len(prefix):]))

    def throttle(self, kbps_down, latency_ms=0, kbps_up=None):
        """Emulates a link of kbps_down kbit/s down (kbps_up up, default the same) and latency_ms
        per request for every request of the page and of its dedicated workers, fetch() bodies
        read as streams included; throttle(None) lifts it. Network.emulateNetworkConditionsByRule
        on the page's session and on each worker's (Chromium 156): the page's alone leaves a
        worker's fetches unthrottled (measured; tests/viewer/web/README.md has the figures)."""
        rules = []
        if kbps_down is not None:
            up = kbps_down if kbps_up is None else kbps_up
            rules = [{"urlPattern": "", "latency": latency_ms,
                      "downloadThroughput": kbps_down * 1000 / 8,
                      "uploadThroughput": up * 1000 / 8}]
        self._rules = rules
        for session in [True, *self._workers]:
            self.send("Network.emulateNetworkConditionsByRule",
                      {"offline": False, "matchedNetworkConditions": rules}, session=session)

    def metrics(self, mark="first-frame"):
        """Milliseconds from navigation start (performance.timeOrigin) to: the page's
        performance.mark(mark) ("mark", None when not set yet), and the navigation's
        responseEnd, domContentLoadedEventEnd and loadEventEnd."""
        return self.eval("""(() => {
          const n = performance.getEntriesByType('navigation')[0] || {};
          const m = performance.getEntriesByName(%s, 'mark')[0];
          return {mark: m ? m.startTime : null, responseEnd: n.responseEnd ?? null,
                  domContentLoaded: n.domContentLoadedEventEnd ?? null,
                  load: n.loadEventEnd ?? null};
        })()""" % json.dumps(mark))


@contextlib.contextmanager
def serve(directory):
    """Serves directory over HTTP on 127.0.0.1 at a free port, in a thread, for the with block;
    yields the base URL ("http://127.0.0.1:PORT/"). The server is shut down at the end."""

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(directory))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    server.daemon_threads = True
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield "http://127.0.0.1:%d/" % server.server_address[1]
    finally:
        server.shutdown()
        server.server_close()
        thread.join(5)


class _Process:
    """A child started by posix_spawn in a session of its own (Popen cannot place fds 3 and 4)."""

    def __init__(self, args, env, file_actions):
        self.pid = os.posix_spawn(args[0], args, env, file_actions=file_actions, setsid=True)
        self.returncode = None

    def poll(self):
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout):
        deadline = time.monotonic() + timeout
        while self.poll() is None:
            if time.monotonic() >= deadline:
                raise TimeoutError("pid %d still runs after %.1f s" % (self.pid, timeout))
            time.sleep(0.02)
        return self.returncode


def _high(*fds):
    """The fds moved to numbers above 9 (close-on-exec, like os.pipe's)."""
    moved = []
    for fd in fds:
        moved.append(fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10))
        os.close(fd)
    return moved


def _console_entry(method, params):
    """A console, exception or log event as an entry of Browser.console (None for others)."""
    if method == "Runtime.consoleAPICalled":
        level = {"warning": "warning", "error": "error", "assert": "error", "debug": "debug",
                 "info": "info"}.get(params.get("type"), "log")
        return {"level": level, "source": "console",
                "text": " ".join(_remote_text(a) for a in params.get("args", []))}
    if method == "Runtime.exceptionThrown":
        d = params.get("exceptionDetails", {})
        text = d.get("exception", {}).get("description") or d.get("text", "")
        return {"level": "error", "source": "exception", "text": text}
    if method == "Log.entryAdded":
        e = params.get("entry", {})
        level = {"verbose": "debug"}.get(e.get("level"), e.get("level", "info"))
        text = e.get("text", "") + (" " + e["url"] if e.get("url") else "")
        return {"level": level, "source": "log", "text": text}
    return None


def _remote_text(obj):
    """A console argument (a DevTools RemoteObject) as text."""
    if "value" in obj:
        v = obj["value"]
        return v if isinstance(v, str) else json.dumps(v)
    return obj.get("description") or obj.get("unserializableValue") or obj.get("type", "")
