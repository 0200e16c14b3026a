// Private: a little binary encoder/decoder for same-machine state files (run/checkpoint.h and
// the effects' saveState()). Values are copied as their native bytes (trivially copyable
// types only); every read is bounds-checked and throws FormatError naming `what`.
#pragma once

#include <sdfcloth/util/errors.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace sdfcloth::bytes {

class Writer {
public:
    template <class T>
    void pod(const T& v)
    {
        static_assert(std::is_trivially_copyable_v<T>);
        mOut.append(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    void str(std::string_view s)
    {
        pod(std::uint64_t(s.size()));
        mOut.append(s.data(), s.size());
    }
    template <class T>
    void vec(const std::vector<T>& v)
    {
        static_assert(std::is_trivially_copyable_v<T>);
        pod(std::uint64_t(v.size()));
        if (!v.empty()) mOut.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
    const std::string& data() const { return mOut; }
    std::string take() { return std::move(mOut); }

private:
    std::string mOut;
};

class Reader {
public:
    Reader(std::string_view data, std::string what) : mData(data), mWhat(std::move(what)) {}

    template <class T>
    T pod()
    {
        static_assert(std::is_trivially_copyable_v<T>);
        need(sizeof(T));
        T v;
        std::memcpy(&v, mData.data() + mPos, sizeof(T));
        mPos += sizeof(T);
        return v;
    }
    std::string str()
    {
        const std::uint64_t n = pod<std::uint64_t>();
        need(n);
        std::string s(mData.substr(mPos, std::size_t(n)));
        mPos += std::size_t(n);
        return s;
    }
    template <class T>
    std::vector<T> vec()
    {
        static_assert(std::is_trivially_copyable_v<T>);
        const std::uint64_t n = pod<std::uint64_t>();
        if (n > (mData.size() - mPos) / sizeof(T)) fail("an array of " + std::to_string(n) + " items runs past the end");
        std::vector<T> v(static_cast<std::size_t>(n));
        if (n) std::memcpy(v.data(), mData.data() + mPos, std::size_t(n) * sizeof(T));
        mPos += std::size_t(n) * sizeof(T);
        return v;
    }
    bool atEnd() const { return mPos == mData.size(); }
    /// Throws unless everything was read.
    void finish() const
    {
        if (!atEnd()) fail(std::to_string(mData.size() - mPos) + " unexpected bytes at the end");
    }
    [[noreturn]] void fail(const std::string& why) const { throw FormatError(mWhat + ": " + why); }

private:
    void need(std::uint64_t n) const
    {
        if (n > mData.size() - mPos) fail("ends early (truncated)");
    }
    std::string_view mData;
    std::string mWhat;
    std::size_t mPos = 0;
};

} // namespace sdfcloth::bytes
