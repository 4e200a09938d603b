"""Headless Chromium sealed off the network, shared by the browser tests (the Meshcat replay,
the documentation site): a fresh network namespace where allowed, every host name resolving to
nothing, background services off, and Chromium's net log to tell which URLs a page requested."""

import json
import shutil
import subprocess

__all__ = ["chromium", "network_namespace", "headless", "page_requests", "outside_requests"]

OFFLINE_SCHEMES = ("file:", "data:", "blob:")


def chromium():
    """The path of a Chromium (or Chrome) executable, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def network_namespace():
    """``["unshare", "-n"]`` where this machine lets us start a process in a fresh network
    namespace (no interface but a down loopback), else ``[]``."""
    unshare = shutil.which("unshare")
    if unshare is None:
        return []
    probe = subprocess.run([unshare, "-n", "true"], capture_output=True, timeout=30, check=False)
    return [unshare, "-n"] if probe.returncode == 0 else []


def headless(browser, url, *, profile, net_log, budget_ms, args=(), timeout=120):
    """Run headless Chromium on ``url`` sealed off the network (``args`` e.g.
    ``["--screenshot=PATH"]`` or ``["--dump-dom"]``); returns the CompletedProcess (text)."""
    cmd = [*network_namespace(), browser, "--headless", "--no-sandbox",
           "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--disable-domain-reliability", "--no-pings",
           "--host-resolver-rules=MAP * ~NOTFOUND", f"--log-net-log={net_log}",
           "--net-log-capture-mode=Default", f"--user-data-dir={profile}",
           "--window-size=1000,700", f"--virtual-time-budget={budget_ms}", *args, url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)


def page_requests(net_log):
    """``(the number of requests logged, the URLs the page requested)`` from Chromium's net log
    (URL_REQUEST_START_JOB events). Chromium's own services (component updater, network time,
    the new-tab page's prefetches, device check-in) log ``initiator: "not an origin"`` with a
    network isolation key of ``"null null"`` or of their own site (``https://google.com``); a
    request the page makes carries the page's origin as initiator (``"null"`` for a file: page)
    or the page's key (``file://``). File: URLs are read without a network request, so the
    page's own loads do not appear at all."""
    text = net_log.read_text()
    try:
        log = json.loads(text)
    except ValueError:  # a log cut short: close its event list
        log = json.loads(text.rstrip().rstrip(",") + "]}")
    start_job = log["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"]
    count, page = 0, []
    for event in log.get("events", []):
        params = event.get("params") or {}
        if event.get("type") != start_job or "url" not in params:
            continue
        count += 1
        key = params.get("network_isolation_key", "null null")
        internal = (params.get("initiator") == "not an origin"
                    and not key.startswith(OFFLINE_SCHEMES))
        if not internal:
            page.append(params["url"])
    return count, page


def outside_requests(net_log):
    """The URLs a page requested that are not file:, data: or blob: URLs."""
    _, requests = page_requests(net_log)
    return [url for url in requests if not url.startswith(OFFLINE_SCHEMES)]
